#include "utility_controller/greedy/GreedyPolicy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "common/dynamics/VsgAlgebra.h"
#include "common/dynamics/VsgResponse.h"
#include "common/scenario/ScenarioLoader.h"
#include "utility_controller/mpc/StepMismatch.h"

namespace gei::greedy {

using scenario::SwitchType;

namespace {

// The baseline's dispatch: the point of the range nearest to zero net power (a house
// that can carry itself is asked to; one that cannot draws as little as it can).
std::vector<double> baselineDispatch(const state::FlexRange& r) {
  std::vector<double> p(r.lower_kw.size());
  for (size_t j = 0; j < p.size(); ++j) p[j] = std::clamp(0.0, r.lower_kw[j], r.upper_kw[j]);
  return p;
}

// Per-phase kW a house would draw in interval 1 at the baseline's dispatch.
std::array<double, 3> housePhaseKw(const scenario::HouseSpec& h, const std::map<int, state::FlexRange>& ranges) {
  std::array<double, 3> kw{};
  auto it = ranges.find(h.id);
  if (h.phases.empty() || it == ranges.end() || it->second.lower_kw.empty()) return kw;
  const double p = baselineDispatch(it->second)[0] / static_cast<double>(h.phases.size());
  for (int ph : h.phases) kw[static_cast<std::size_t>(ph - 1)] += p;
  return kw;
}

dynamics::VsgParams vsgOf(const scenario::GfmSpec& g) {
  return {g.s_rated_kva, g.inertia_h_s, g.damping_pu, g.droop_pu, g.governor_tau_s};
}

// What an island would do in interval 1 with this load, by the MPC's algebra
// (VsgResponse.h) within the MPC's margins: each GFM phase within its share of the rating,
// and, off the TG, the step from the GFMs' present output within the RoCoF, nadir and band
// limits and the settled frequency within the QSS limit. Empty when safe, else why not.
std::string islandProblem(const scenario::Scenario& s, const state::GridSnapshot& grid, const std::vector<int>& gfms,
                          bool tg, const std::array<double, 3>& phase_kw, double pv_kw, double mismatch_kw) {
  const double cap_keep = 1.0 - s.mpc.capacity_margin, f_keep = 1.0 - s.mpc.frequency_margin;
  double phase_cap = tg ? s.tg.s_rated_kva / 3.0 : 0.0;
  for (int g : gfms) phase_cap += s.gfms[static_cast<std::size_t>(g)].s_rated_kva / 3.0;
  for (double p : phase_kw)
    if (p > cap_keep * phase_cap) return "a phase over its share of the rating";
  if (tg || gfms.empty()) return {};
  std::vector<dynamics::GfmUnit> units;
  // The houses' and PVs' sum leaves the network's losses out: the step counts from the
  // output less them, the settled frequency from the sum plus them.
  double now_kw = 0, loss_kw = 0, f_now = dynamics::kNominalFrequencyHz;
  for (int g : gfms) {
    const auto gi = static_cast<std::size_t>(g);
    units.push_back({s.gfms[gi].name, vsgOf(s.gfms[gi]), 0.0, 0.0});
    if (gi < grid.gfms.size())
      now_kw += grid.gfms[gi].p_kw - grid.gfms[gi].loss_kw, loss_kw += grid.gfms[gi].loss_kw, f_now = grid.gfms[gi].f_hz;
  }
  const auto eq = dynamics::equivalentVsg(units).params;
  // PVs are curtailed to the least loaded phase (below, in planGreedy).
  const double pv_used = std::min(pv_kw, std::max(0.0, *std::min_element(phase_kw.begin(), phase_kw.end())));
  const double net_kw = std::max(0.0, phase_kw[0] + phase_kw[1] + phase_kw[2] - pv_used);
  const auto& lim = s.limits;
  const double nom = dynamics::kNominalFrequencyHz;
  // Both ends of the stated mismatch (StepMismatch.h) of the realized step.
  for (double e : {-mismatch_kw, mismatch_kw}) {
    const dynamics::VsgResponse r(eq, net_kw - now_kw + e, 0.0);
    if (std::abs(r.peakRateHzPerS()) > f_keep * lim.rocof_hz_per_s) return "RoCoF";
    if (std::max(-r.lowestHz(), r.highestHz()) > f_keep * lim.nadir_max_deviation_hz) return "nadir";
    if (f_now + r.lowestHz() < nom - f_keep * (nom - lim.frequency_min_hz) ||
        f_now + r.highestHz() > nom + f_keep * (lim.frequency_max_hz - nom))
      return "frequency band";
    if (std::abs(dynamics::qssDeviationHz(net_kw + loss_kw + e, eq)) > f_keep * lim.qss_max_deviation_hz) return "QSS";
  }
  return {};
}

}  // namespace

state::PlanDecision planGreedy(const scenario::Scenario& s, const state::GridSnapshot& grid,
                               const std::map<int, state::FlexRange>& ranges, const PvForecast& pv) {
  state::PlanDecision plan;
  const int nb = static_cast<int>(s.blocks.size());
  std::vector<bool> energized = grid.block_energized;
  std::vector<int> island = grid.block_island;

  // Each island's GFMs, per-phase house load and available PV at the start of the step.
  std::map<int, std::vector<int>> island_gfms;
  for (size_t g = 0; g < s.gfms.size(); ++g) {
    const int isl = island[s.gfms[g].block];
    if (isl >= 0 && !(g < grid.gfms.size() && grid.gfms[g].tripped)) island_gfms[isl].push_back(static_cast<int>(g));
  }
  const int tg_island = grid.tg_connected ? island[s.tg.block] : -1;
  std::map<int, std::array<double, 3>> phase_kw;
  std::map<int, double> pv_kw;
  auto addPv = [&](int b, int isl) {
    for (size_t i = 0; i < s.pvs.size(); ++i)
      if (s.pvs[i].block == b && !pv[i].empty()) pv_kw[isl] += std::max(0.0, pv[i][0]);
  };
  std::map<int, mpc::IslandHouses> island_houses;  // what the stated mismatch needs (StepMismatch.h)
  auto addHouse = [&](const scenario::HouseSpec& h, double sign) {
    const auto kw = housePhaseKw(h, ranges);
    for (int p = 0; p < 3; ++p) phase_kw[island[h.block]][static_cast<std::size_t>(p)] += sign * kw[static_cast<std::size_t>(p)];
    const double total = kw[0] + kw[1] + kw[2];
    auto& counted = island_houses[island[h.block]];
    if (scenario::hasGei(s, h.id)) counted.gei_houses += sign > 0 ? 1 : -1;
    else counted.passive_forecast_sq_sum_kw2 += sign * total * total;
  };
  const auto mismatch = mpc::mismatchOf(s.mpc);
  auto safe = [&](int isl) {
    return islandProblem(s, grid, island_gfms[isl], isl == tg_island, phase_kw[isl], pv_kw[isl],
                         mpc::statedMismatchKw(mismatch, island_houses[isl]))
        .empty();
  };
  for (int b = 0; b < nb; ++b)
    if (energized[b]) addPv(b, island[b]);
  // The houses served now stay served (in blocks still energized).
  std::set<int> served;
  for (int id : grid.served_houses)
    if (const auto* h = s.house(id); h != nullptr && energized[h->block]) served.insert(id), addHouse(*h, 1.0);

  // Expand each island by ESWs from blocks energized at the start of the step
  // (ESW_1 looks at the previous step's states), in switch order. A block comes in
  // without its houses (its PVs curtailed to the load add nothing the GFMs must absorb);
  // the houses follow one by one below.
  const std::vector<bool> energized_at_start = energized;
  for (size_t i = 0; i < s.switches.size(); ++i) {
    const auto& w = s.switches[i];
    if (grid.switch_closed[i] || w.type != SwitchType::kEsw) continue;
    int from = -1, to = -1;
    if (energized_at_start[w.block_a] && !energized[w.block_b]) from = w.block_a, to = w.block_b;
    if (energized_at_start[w.block_b] && !energized[w.block_a]) from = w.block_b, to = w.block_a;
    if (from < 0 || to == s.tg.block) continue;
    const int isl = island[from];
    if (!safe(isl)) continue;
    addPv(to, isl);
    energized[to] = true;
    island[to] = isl;
    plan.close_switches.push_back(w.name);
  }

  // Houses of energized blocks are picked up in id order while their island stays safe
  // (islandProblem): a house that would break a limit waits for a later step.
  for (const auto& h : s.houses) {
    if (!energized[h.block] || served.count(h.id)) continue;
    addHouse(h, 1.0);
    if (safe(island[h.block])) served.insert(h.id);
    else addHouse(h, -1.0);
  }

  // Merge islands through SSWs whose two sides were energized at the start of the step
  // and are separate islands; resynchronize with the TG once it is available.
  for (size_t i = 0; i < s.switches.size(); ++i) {
    const auto& w = s.switches[i];
    if (grid.switch_closed[i] || w.type != SwitchType::kSsw) continue;
    const bool touches_tg = w.block_a == s.tg.block || w.block_b == s.tg.block;
    if (touches_tg && !grid.tg_available) continue;
    if (!energized_at_start[w.block_a] || !energized_at_start[w.block_b]) continue;
    if (island[w.block_a] == island[w.block_b]) continue;
    plan.close_switches.push_back(w.name);
  }

  // Frequency references: islands about to merge are brought to a common frequency, the
  // highest of theirs (the TG's 60 Hz when it is the partner).
  for (size_t g = 0; g < s.gfms.size(); ++g) {
    state::PlanDecision::Gfm gp;
    gp.name = s.gfms[g].name;
    gp.v_ref_pu = s.gfms[g].v_ref_pu;
    // Its share (by droop) of its island's stated mismatch, as the houses were checked.
    const int isl = island[s.gfms[g].block];
    if (isl >= 0 && isl != tg_island) {
      auto weight = [&](int i) { return mpc::droopWeight(s.gfms[i].s_rated_kva, s.gfms[i].damping_pu, s.gfms[i].droop_pu); };
      double total = 0;
      for (int i : island_gfms[isl]) total += weight(i);
      if (total > 0) gp.mismatch_kw = mpc::statedMismatchKw(mismatch, island_houses[isl]) * weight(static_cast<int>(g)) / total;
    }
    plan.gfms.push_back(gp);
  }
  // The droop frequency of each GFM at its present output (Drop_frequency without shift).
  auto droopHz = [&](size_t g) {
    const auto& spec = s.gfms[g];
    const double p = g < grid.gfms.size() ? grid.gfms[g].p_kw : 0.0;
    return 60.0 * (1.0 - p / (spec.s_rated_kva * (spec.damping_pu + spec.droop_pu)));
  };
  bool merging = false, joining_tg = false;
  for (const auto& name : plan.close_switches)
    for (const auto& w : s.switches)
      if (w.name == name && w.type == SwitchType::kSsw) {
        merging = true;
        joining_tg = joining_tg || w.block_a == s.tg.block || w.block_b == s.tg.block;
      }
  if (merging) {
    double target_hz = 0;
    for (size_t g = 0; g < s.gfms.size(); ++g) target_hz = std::max(target_hz, droopHz(g));
    if (joining_tg) target_hz = 60.0;
    for (size_t g = 0; g < s.gfms.size(); ++g) plan.gfms[g].f_shift_hz = target_hz - droopHz(g);
    // A reference step moves the frequency too (VsgResponse.h): a shift that would break
    // the RoCoF or nadir limit waits, and so does the merge.
    const double f_keep = 1.0 - s.mpc.frequency_margin;
    bool shifts_safe = true;
    for (size_t g = 0; g < s.gfms.size(); ++g) {
      const dynamics::VsgResponse r(vsgOf(s.gfms[g]), 0.0, plan.gfms[g].f_shift_hz);
      shifts_safe = shifts_safe && std::abs(r.peakRateHzPerS()) <= f_keep * s.limits.rocof_hz_per_s &&
             std::max(-r.lowestHz(), r.highestHz()) <= f_keep * s.limits.nadir_max_deviation_hz;
    }
    if (!shifts_safe) {
      for (auto& gp : plan.gfms) gp.f_shift_hz = 0.0;
      std::erase_if(plan.close_switches, [&](const std::string& name) {
        for (const auto& w : s.switches)
          if (w.name == name) return w.type == SwitchType::kSsw;
        return false;
      });
    }
  }

  // Every served house at the baseline dispatch (a passive house's range is its forecast).
  for (const auto& h : s.houses) {
    if (!served.count(h.id)) continue;
    plan.served_houses.push_back(h.id);
    auto it = ranges.find(h.id);
    if (it == ranges.end()) continue;
    plan.dispatch_kw[h.id] = baselineDispatch(it->second);
  }
  std::sort(plan.served_houses.begin(), plan.served_houses.end());
  // PVs share the island's house load in proportion to their forecast, up to its least
  // loaded phase, so that no GFM phase is made to absorb a surplus whatever phases the PVs
  // and the single-phase houses are on (the GFM would overfrequency, overcharge, and absorb
  // beyond a phase's rating).
  std::map<int, double> island_house_kw;
  for (const auto& [isl, kw] : phase_kw) island_house_kw[isl] = std::max(0.0, *std::min_element(kw.begin(), kw.end()));
  std::map<int, double> island_pv_kw;
  for (size_t i = 0; i < s.pvs.size(); ++i)
    if (energized[s.pvs[i].block] && !pv[i].empty()) island_pv_kw[island[s.pvs[i].block]] += pv[i][0];
  for (size_t i = 0; i < s.pvs.size(); ++i) {
    const int isl = energized[s.pvs[i].block] ? island[s.pvs[i].block] : -1;
    double cap = 0;
    if (isl >= 0 && !pv[i].empty() && island_pv_kw[isl] > 0)
      cap = pv[i][0] * std::clamp(std::max(0.0, island_house_kw[isl]) / island_pv_kw[isl], 0.0, 1.0);
    plan.pv_max_kw[s.pvs[i].name] = cap;
  }
  return plan;
}

}  // namespace gei::greedy
