#include "utility_controller/mpc/PlanVerifier.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "common/dynamics/IslandSimulator.h"

namespace gei::mpc {
namespace {

// Union-find over blocks.
struct Islands {
  std::vector<int> parent;
  explicit Islands(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int b) { return parent[b] == b ? b : parent[b] = find(parent[b]); }
  void join(int a, int b) { parent[find(a)] = find(b); }
};

dynamics::VsgParams paramsOf(const milp::Gfm& g) {
  return {g.s_rated_kva, g.h_s, g.damping_pu, g.droop_pu, g.governor_tau_s};
}

double planKw(const milp::GfmPlan& g) {
  double p = 0;
  for (const auto& ph : g.p_kw)
    if (!ph.empty()) p += ph[0];
  return p;
}

// GFMs of one island now, settled at its measured frequency with the shifts applied now:
// the state to simulate from, their settled and measured outputs, and the units with the
// plan's shifts for interval 1.
struct SettledGroup {
  dynamics::IslandState state;
  double settled_kw = 0, now_kw = 0;
  std::vector<dynamics::GfmUnit> planned;
};

SettledGroup settledGroup(const milp::BlackStartInput& in, const milp::BlackStartPlan& plan,
                          const std::vector<std::size_t>& members, double f_nom_hz) {
  SettledGroup out;
  out.state.f_hz = in.gfms[members.front()].f_now_hz;
  const double dw = (out.state.f_hz - f_nom_hz) / f_nom_hz;
  for (std::size_t g : members) {
    const auto& G = in.gfms[g];
    const double dwi = dw - G.shift_now_hz / f_nom_hz;
    out.state.p_m_kw.push_back(-G.droop_pu * G.s_rated_kva * dwi);
    out.settled_kw += -(G.damping_pu + G.droop_pu) * G.s_rated_kva * dwi;
    out.now_kw += G.p_now_kw;
    out.planned.push_back({G.name, paramsOf(G), 0.0, plan.gfms[g].shift_hz.empty() ? 0.0 : plan.gfms[g].shift_hz[0]});
  }
  return out;
}

}  // namespace

std::string PlanVerdict::describe() const {
  if (ok) return "ok";
  std::ostringstream o;
  bool first = true;
  for (const auto& g : gfms) {
    if (g.ratio <= 1.0) continue;
    o << (first ? "" : "; ") << g.name << ": " << g.worst << " at " << g.ratio << " of its limit (step "
      << g.step_kw << " kW, shift step " << g.shift_step_hz << " Hz";
    if (std::isfinite(g.step_before_merge_kw)) o << ", its island's step before the merge " << g.step_before_merge_kw << " kW";
    o << "; simulated f " << g.f_min_hz << "-" << g.f_max_hz
      << " Hz, RoCoF " << g.rocof_hz_s << " Hz/s, QSS " << g.f_end_hz << " Hz)";
    first = false;
  }
  return o.str();
}

PlanVerdict verifyFirstInterval(const milp::BlackStartInput& in, const milp::BlackStartPlan& plan,
                                const VerifyLimits& lim) {
  PlanVerdict verdict;
  const auto& net = in.network;
  const std::size_t nb = net.blocks.size();
  if (plan.n < 1 || plan.gfms.size() != in.gfms.size()) return verdict;

  // The islands of interval 1: energized blocks joined by closed switches.
  Islands next(nb);
  for (std::size_t s = 0; s < net.switches.size(); ++s) {
    const auto& w = net.switches[s];
    if (plan.switch_closed[s][0] && plan.block_energized[w.block_a][0] && plan.block_energized[w.block_b][0])
      next.join(w.block_a, w.block_b);
  }
  const int tg_block = in.tg.bus >= 0 ? net.buses[in.tg.bus].block : -1;
  const bool tg_on = !in.tg.available.empty() && in.tg.available.front();

  std::vector<int> island_of(in.gfms.size(), -1);
  std::vector<int> roots;
  for (std::size_t g = 0; g < in.gfms.size(); ++g) {
    const int b = net.buses[in.gfms[g].bus].block;
    if (!plan.block_energized[b][0]) continue;
    const int root = next.find(b);
    if (tg_on && tg_block >= 0 && plan.block_energized[tg_block][0] && next.find(tg_block) == root) continue;
    auto it = std::find(roots.begin(), roots.end(), root);
    island_of[g] = static_cast<int>(it - roots.begin());
    if (it == roots.end()) roots.push_back(root);
  }
  verdict.gfms.resize(in.gfms.size());
  for (std::size_t g = 0; g < in.gfms.size(); ++g) {
    auto& v = verdict.gfms[g];
    v.name = in.gfms[g].name;
    v.island = island_of[g];
    v.step_kw = planKw(plan.gfms[g]) - in.gfms[g].p_now_kw;
    v.shift_step_hz = (plan.gfms[g].shift_hz.empty() ? 0.0 : plan.gfms[g].shift_hz[0]) - in.gfms[g].shift_now_hz;
  }

  for (int isl = 0; isl < static_cast<int>(roots.size()); ++isl) {
    // Members grouped by the island they are in now (a merge joins groups); a GFM whose
    // block is dead now starts a group of its own.
    std::map<int, std::vector<std::size_t>> groups;
    for (std::size_t g = 0; g < in.gfms.size(); ++g) {
      if (island_of[g] != isl) continue;
      const auto& blk = net.blocks[net.buses[in.gfms[g].bus].block];
      groups[blk.energized_now ? blk.island_now : -1 - static_cast<int>(g)].push_back(g);
    }
    dynamics::IslandSimOptions o;
    o.duration_s = static_cast<double>(in.horizon.dt_s);
    o.dt_s = lim.sim_dt_s;
    o.f_nom_hz = in.gfms.front().f_nom_hz;
    std::vector<dynamics::GfmUnit> units;
    std::vector<std::size_t> order;
    dynamics::IslandState state;
    double before_kw = 0, step_kw = 0;
    for (const auto& [key, members] : groups) {
      // Settled now at the measured frequency with the shifts applied now.
      std::vector<dynamics::GfmUnit> now;
      for (std::size_t g : members) now.push_back({in.gfms[g].name, paramsOf(in.gfms[g]), 0.0, in.gfms[g].shift_now_hz});
      auto settled = settledGroup(in, plan, members, o.f_nom_hz);
      const auto& st = settled.state;
      before_kw += settled.settled_kw;
      for (std::size_t g : members) step_kw += verdict.gfms[g].step_kw;
      units.insert(units.end(), settled.planned.begin(), settled.planned.end());
      order.insert(order.end(), members.begin(), members.end());
      if (state.p_m_kw.empty()) {
        state = st;
      } else {
        std::vector<dynamics::GfmUnit> earlier(units.begin(), units.end() - static_cast<long>(now.size()));
        state = dynamics::mergeStates(earlier, state, now, st);
      }
    }
    for (std::size_t g : order) {
      verdict.gfms[g].f_min_hz = std::numeric_limits<double>::infinity();
      verdict.gfms[g].f_max_hz = -std::numeric_limits<double>::infinity();
      verdict.gfms[g].f_start_hz = state.f_hz;
    }
    // Both ends of the island's stated mismatch (one simulation when there is none): the
    // houses the plan serves in interval 1 in this island.
    IslandHouses served;
    for (std::size_t h = 0; h < in.houses.size() && h < plan.houses.size(); ++h) {
      const auto& H = in.houses[h];
      const auto& hp = plan.houses[h];
      if (hp.picked_up.empty() || !hp.picked_up[0] || hp.dispatch_kw.empty()) continue;
      const int b = net.buses[H.bus].block;
      if (!plan.block_energized[b][0] || next.find(b) != roots[isl]) continue;
      if (H.has_gei) ++served.gei_houses;
      else served.passive_forecast_sq_sum_kw2 += hp.dispatch_kw[0] * hp.dispatch_kw[0];
    }
    const double mismatch_kw = statedMismatchKw(lim.mismatch, served);
    auto weightOf = [&](std::size_t g) { return droopWeight(in.gfms[g].s_rated_kva, in.gfms[g].damping_pu, in.gfms[g].droop_pu); };
    double weight = 0;
    for (std::size_t g : order) weight += weightOf(g);
    for (std::size_t g : order) verdict.gfms[g].mismatch_kw = weight > 0 ? mismatch_kw * weightOf(g) / weight : 0.0;
    std::vector<double> ends{step_kw - mismatch_kw};
    if (mismatch_kw > 0.0) ends.push_back(step_kw + mismatch_kw);
    const double keep = 1.0 - lim.tolerance, nom = o.f_nom_hz;
    auto ratio = [&](double excursion, double room) { return room > 0 ? excursion / (keep * room) : 1e9; };
    // One simulation's excursions against the limits, noted on `members`; `merged`: the
    // interval's island (else an island before its synchronizing close: its settling is
    // the merge's, so no QSS).
    auto judge = [&](const dynamics::IslandSimResult& r, const std::vector<std::size_t>& members, bool merged) {
      for (std::size_t g : members) {
        auto& v = verdict.gfms[g];
        auto note = [&](double x, const char* what) {
          if (x > v.ratio) v.ratio = x, v.worst = what;
        };
        if (r.status != dynamics::SimStatus::kOk) {
          note(1e9, "simulation diverged");
          continue;
        }
        v.f_min_hz = std::min(v.f_min_hz, r.f_min_hz);
        v.f_max_hz = std::max(v.f_max_hz, r.f_max_hz);
        if (std::abs(r.rocof_max_hz_s) > std::abs(v.rocof_hz_s)) v.rocof_hz_s = r.rocof_max_hz_s;
        note(ratio(nom - r.f_min_hz, nom - lim.frequency_min_hz), merged ? "band (low)" : "band (low) before the merge");
        note(ratio(r.f_max_hz - nom, lim.frequency_max_hz - nom), merged ? "band (high)" : "band (high) before the merge");
        note(ratio(std::max(r.f_start_hz - r.f_min_hz, r.f_max_hz - r.f_start_hz), lim.nadir_max_deviation_hz),
             merged ? "nadir" : "nadir before the merge");
        note(ratio(std::abs(r.rocof_max_hz_s), lim.rocof_hz_per_s), merged ? "RoCoF" : "RoCoF before the merge");
        if (!merged) continue;
        v.f_end_hz = r.f_end_hz;
        note(ratio(std::abs(r.f_end_hz - nom), lim.qss_max_deviation_hz), "QSS");
      }
    };
    for (double end_kw : ends) judge(dynamics::simulateIsland(units, state, {{0.0, before_kw + end_kw}}, o), order, true);

    // Islands live now that synchronize in interval 1 run apart until the synchronizer
    // closes (any instant of the interval, or never): each is checked alone with its own
    // blocks' planned load (a block an ESW energizes loads only its side) and the shifts.
    int live_groups = 0;
    for (const auto& kv : groups) live_groups += kv.first >= 0 ? 1 : 0;
    if (live_groups < 2) continue;
    Islands apart(nb);
    for (std::size_t sw = 0; sw < net.switches.size(); ++sw) {
      const auto& w = net.switches[sw];
      if (!plan.switch_closed[sw][0] || !plan.block_energized[w.block_a][0] || !plan.block_energized[w.block_b][0]) continue;
      const auto &A = net.blocks[w.block_a], &B = net.blocks[w.block_b];
      if (!w.closed_now && A.energized_now && B.energized_now && A.island_now != B.island_now) continue;  // the tie
      apart.join(w.block_a, w.block_b);
    }
    std::map<int, double> load_kw, houses_sq_kw2;  // by apart root: planned net load, passive forecasts^2
    std::map<int, int> gei_houses;
    for (std::size_t h = 0; h < in.houses.size() && h < plan.houses.size(); ++h) {
      const auto& hp = plan.houses[h];
      if (hp.picked_up.empty() || !hp.picked_up[0] || hp.dispatch_kw.empty()) continue;
      const int b = net.buses[in.houses[h].bus].block;
      if (!plan.block_energized[b][0] || next.find(b) != roots[isl]) continue;
      load_kw[apart.find(b)] += hp.dispatch_kw[0];
      if (in.houses[h].has_gei) ++gei_houses[apart.find(b)];
      else houses_sq_kw2[apart.find(b)] += hp.dispatch_kw[0] * hp.dispatch_kw[0];
    }
    for (std::size_t p = 0; p < in.pvs.size() && p < plan.pv_kw.size(); ++p) {
      const int b = net.buses[in.pvs[p].bus].block;
      if (!plan.pv_kw[p].empty() && plan.block_energized[b][0] && next.find(b) == roots[isl])
        load_kw[apart.find(b)] -= plan.pv_kw[p][0];
    }
    for (const auto& [key, members] : groups) {
      if (key < 0) continue;
      const int root = apart.find(net.buses[in.gfms[members.front()].bus].block);
      const auto alone = settledGroup(in, plan, members, o.f_nom_hz);
      const double step_alone = load_kw[root] - alone.now_kw;
      const double e_alone = statedMismatchKw(lim.mismatch, {houses_sq_kw2[root], gei_houses[root]});
      for (std::size_t g : members) {
        verdict.gfms[g].step_before_merge_kw = step_alone;
        verdict.gfms[g].mismatch_before_merge_kw = e_alone;
      }
      std::vector<double> alone_ends{step_alone - e_alone};
      if (e_alone > 0.0) alone_ends.push_back(step_alone + e_alone);
      for (double end_kw : alone_ends)
        judge(dynamics::simulateIsland(alone.planned, alone.state, {{0.0, alone.settled_kw + end_kw}}, o), members, false);
    }
  }
  for (const auto& v : verdict.gfms)
    if (v.ratio > 1.0) verdict.ok = false;
  return verdict;
}

namespace {

// The cut for a failed check, into `in`, in this order:
// - an island failing alone before its synchronizing close: no pickup by ESW while it
//   synchronizes (the MILP cannot see that side's load alone; skipped when its step alone
//   is no rise beyond its stated mismatch: no pickup is what fails), then no
//   synchronizing close in interval 1 (each island planned as itself);
// - out of the band with a step no larger than its stated mismatch: a smaller step cannot
//   help (the mismatch of the loads already served is there at zero step), so that GFM's
//   band rows hold for the whole mismatch and the MILP must move the frequency away from
//   the edge (Gfm::first_band_full_mismatch). Not for an island alone before its merge:
//   the MILP's rows see its output after the merge, which the merge may lower;
// - else a smaller room for the failing GFMs' first step (Gfm::first_step_scale).
void addRepairCut(const PlanVerdict& verdict, milp::BlackStartInput& in) {
  bool before_merge = false, pickup_alone = false;
  for (const auto& v : verdict.gfms) {
    if (v.ratio <= 1.0 || v.worst.find("before the merge") == std::string::npos) continue;
    before_merge = true;
    pickup_alone |= v.step_before_merge_kw > v.mismatch_before_merge_kw;  // a load rise: a pickup
  }
  if (pickup_alone && !in.options.sync_before_pickup_first) {
    in.options.sync_before_pickup_first = true;
  } else if (before_merge && !in.options.no_sync_first) {
    in.options.no_sync_first = true;
  } else {
    for (std::size_t g = 0; g < verdict.gfms.size(); ++g) {
      const auto& v = verdict.gfms[g];
      if (v.ratio <= 1.0) continue;
      const bool band = v.worst == "band (low)" || v.worst == "band (high)";
      if (band && std::abs(v.step_kw) <= v.mismatch_kw && !in.gfms[g].first_band_full_mismatch)
        in.gfms[g].first_band_full_mismatch = true;
      else
        in.gfms[g].first_step_scale = std::max(0.02, in.gfms[g].first_step_scale * std::min(0.9, 0.98 / v.ratio));
    }
  }
}

}  // namespace

VerifiedStep planVerified(milp::BlackStartInput in, const milp::BlackStartPlan* previous, const VerifyLimits& lim,
                          const RepairOptions& options,
                          const std::function<void(bool warn, const std::string& line)>& log) {
  const auto started = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  VerifiedStep out;
  in.options.time_limit_s = std::min(in.options.time_limit_s, options.first_solve_share * options.time_limit_s);
  out.result = milp::planStep(in, previous);
  for (const auto& line : out.result.log) log(false, line);
  out.verdict = verifyFirstInterval(in, out.result.plan, lim);
  while (!out.verdict.ok && out.result.plan.source == milp::PlanSource::Milp) {
    const double left = options.time_limit_s - elapsed();
    if (out.repairs >= options.max_repairs || left < options.min_repair_s) break;
    addRepairCut(out.verdict, in);
    ++out.repairs;
    log(true, "repair " + std::to_string(out.repairs) + ": the first interval fails the frequency check (" +
                  out.verdict.describe() + "); solving again");
    in.options.time_limit_s = left;
    in.options.bound_time_s = 0.0;
    out.result = milp::planStep(in, previous);
    for (const auto& line : out.result.log) log(false, "repair " + std::to_string(out.repairs) + ": " + line);
    out.verdict = verifyFirstInterval(in, out.result.plan, lim);
  }
  if (!out.verdict.ok) {
    log(true, "no plan passed the frequency check after " + std::to_string(out.repairs) + " repairs (" +
                  out.verdict.describe() + "); sending the fallback plan");
    out.result.plan = milp::fallbackPlan(in, "no plan passed the frequency check", previous);
    out.verdict = verifyFirstInterval(in, out.result.plan, lim);  // what the fallback's interval does
  } else if (out.repairs > 0) {
    log(true, "repair " + std::to_string(out.repairs) + " passed the frequency check");
  }
  out.seconds = elapsed();
  return out;
}

}  // namespace gei::mpc
