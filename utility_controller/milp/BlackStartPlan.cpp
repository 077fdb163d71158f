#include "utility_controller/milp/BlackStartPlan.h"

#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <cmath>
#include <unordered_map>

namespace gei::milp {

double BlackStartPlan::servedEnergyKwh() const {
  double e = 0.0;
  const double dt_h = static_cast<double>(dt_s) / 3600.0;
  for (const auto& h : houses)
    for (double p : h.dispatch_kw) e += std::max(0.0, p) * dt_h;
  return e;
}

BlackStartPlan::Step BlackStartPlan::firstStep() const {
  Step s;
  if (n < 1) return s;
  for (std::size_t i = 0; i < switch_names.size(); ++i)
    s.switch_closed.emplace_back(switch_names[i], switch_closed[i][0]);
  for (std::size_t i = 0; i < block_names.size(); ++i)
    s.block_energized.emplace_back(block_names[i], block_energized[i][0]);
  for (const auto& g : gfms) {
    Step::Gfm sg;
    sg.name = g.name;
    for (int p = 0; p < 3; ++p) {
      if (!g.p_kw[p].empty()) sg.p_kw += g.p_kw[p][0];
      if (!g.q_kvar[p].empty()) sg.q_kvar += g.q_kvar[p][0];
    }
    sg.f_hz = g.f_hz.empty() ? 0.0 : g.f_hz[0];
    sg.shift_hz = g.shift_hz.empty() ? 0.0 : g.shift_hz[0];
    s.gfms.push_back(sg);
  }
  for (std::size_t i = 0; i < pv_names.size(); ++i) s.pv_kw.emplace_back(pv_names[i], pv_kw[i][0]);
  for (const auto& h : houses)
    s.houses.push_back(Step::House{h.id, h.picked_up.empty() ? false : static_cast<bool>(h.picked_up[0]),
                                   h.dispatch_kw});
  return s;
}

namespace {

BlackStartPlan skeleton(const BlackStartInput& in) {
  BlackStartPlan p;
  p.n = in.horizon.n;
  p.dt_s = in.horizon.dt_s;
  p.t0_s = in.horizon.t0_s;
  const auto n = static_cast<std::size_t>(p.n);
  for (const auto& s : in.network.switches) p.switch_names.push_back(s.name);
  for (const auto& b : in.network.blocks) p.block_names.push_back(b.name);
  for (const auto& v : in.pvs) p.pv_names.push_back(v.name);
  p.switch_closed.assign(in.network.switches.size(), std::vector<bool>(n, false));
  p.block_energized.assign(in.network.blocks.size(), std::vector<bool>(n, false));
  p.pv_kw.assign(in.pvs.size(), std::vector<double>(n, 0.0));
  for (const auto& g : in.gfms) {
    GfmPlan gp;
    gp.name = g.name;
    const auto& ph = in.network.buses[g.bus].phases;
    for (int q = 0; q < 3; ++q)
      if (ph[q]) {
        gp.p_kw[q].assign(n, 0.0);
        gp.q_kvar[q].assign(n, 0.0);
      }
    gp.f_hz.assign(n, g.f_nom_hz);
    gp.shift_hz.assign(n, 0.0);
    gp.rocof_hz_per_s.assign(n, 0.0);
    gp.nadir_dev_hz.assign(n, 0.0);
    gp.e_kwh.assign(n, g.e_now_kwh);
    p.gfms.push_back(std::move(gp));
  }
  for (const auto& h : in.houses)
    p.houses.push_back(HousePlan{h.id, h.has_gei, std::vector<double>(n, 0.0),
                                 std::vector<bool>(n, false), std::vector<double>(n, 0.0)});
  for (int q = 0; q < 3; ++q) p.tg_p_kw[q].assign(n, 0.0);
  return p;
}

}  // namespace

BlackStartPlan extractPlan(const BlackStartInput& in, const BlackStartModel& model,
                           const SolveOutcome& outcome) {
  BlackStartPlan p = skeleton(in);
  p.source = PlanSource::Milp;
  p.status = toString(outcome.status);
  p.objective = outcome.objective;
  const auto& x = outcome.x;
  const auto& ix = model.index;
  auto val = [&x](int col) { return col >= 0 ? x[static_cast<std::size_t>(col)] : 0.0; };
  auto on = [&](int col) { return val(col) > 0.5; };
  for (int k = 0; k < p.n; ++k) {
    for (std::size_t s = 0; s < p.switch_names.size(); ++s) p.switch_closed[s][k] = on(ix.sw_closed[s][k]);
    for (std::size_t b = 0; b < p.block_names.size(); ++b) p.block_energized[b][k] = on(ix.block_on[b][k]);
    for (std::size_t g = 0; g < p.gfms.size(); ++g) {
      auto& gp = p.gfms[g];
      const auto& c = ix.gfm[g];
      for (int q = 0; q < 3; ++q)
        if (!gp.p_kw[q].empty()) {
          gp.p_kw[q][k] = val(c.p_kw[q][k]);
          gp.q_kvar[q][k] = val(c.q_kvar[q][k]);
        }
      gp.f_hz[k] = val(c.f_hz[k]);
      gp.shift_hz[k] = val(c.shift_eff_hz[k]);
      gp.rocof_hz_per_s[k] = val(c.rocof[k]);
      gp.nadir_dev_hz[k] = val(c.nadir[k]);
      gp.e_kwh[k] = val(c.e_kwh[k]);
    }
    for (std::size_t i = 0; i < p.pv_names.size(); ++i) p.pv_kw[i][k] = val(ix.pv_kw[i][k]);
    for (std::size_t h = 0; h < p.houses.size(); ++h) {
      auto& hp = p.houses[h];
      hp.dispatch_kw[k] = val(ix.house_kw[h][k]);
      hp.shed_kw[k] = val(ix.house_shed_kw[h][k]);
      const int blk = in.network.buses[in.houses[h].bus].block;
      hp.picked_up[k] = in.houses[h].has_gei ? on(ix.block_on[blk][k]) : on(ix.house_on[h][k]);
    }
    for (int q = 0; q < 3; ++q) p.tg_p_kw[q][k] = val(ix.tg_p_kw[q][k]);
  }
  return p;
}

namespace {
// The previous plan's dispatch of house `id` at its interval j (0-based; the last repeated).
std::optional<double> previousDispatch(const BlackStartPlan* previous, const std::string& id, int j) {
  if (previous == nullptr) return std::nullopt;
  for (const auto& h : previous->houses)
    if (h.id == id && !h.dispatch_kw.empty())
      return h.dispatch_kw[static_cast<std::size_t>(std::min<int>(j, static_cast<int>(h.dispatch_kw.size()) - 1))];
  return std::nullopt;
}
}  // namespace

BlackStartPlan fallbackPlan(const BlackStartInput& in, const std::string& reason, const BlackStartPlan* previous) {
  BlackStartPlan p = skeleton(in);
  p.source = PlanSource::Fallback;
  p.status = "fallback: " + reason;
  const auto& net = in.network;
  auto islandOf = [&](int bus) {
    const auto& b = net.blocks[net.buses[bus].block];
    return b.energized_now ? b.island_now : -1;
  };
  // The previous plan's PV setpoint in the interval just ended, by name.
  auto previousPv = [&](const std::string& name) -> std::optional<double> {
    if (previous == nullptr) return std::nullopt;
    for (std::size_t i = 0; i < previous->pv_names.size() && i < previous->pv_kw.size(); ++i)
      if (previous->pv_names[i] == name && !previous->pv_kw[i].empty()) return previous->pv_kw[i][0];
    return std::nullopt;
  };
  for (int k = 0; k < p.n; ++k) {
    for (std::size_t s = 0; s < net.switches.size(); ++s) p.switch_closed[s][k] = net.switches[s].closed_now;
    for (std::size_t b = 0; b < net.blocks.size(); ++b) p.block_energized[b][k] = net.blocks[b].energized_now;
    // Each island's load change per phase against the interval just ended (known where the
    // previous plan had the house), for its PVs to take up below.
    std::map<int, std::array<double, 3>> load_change_kw;
    for (std::size_t h = 0; h < in.houses.size(); ++h) {
      const auto& H = in.houses[h];
      const bool live = islandOf(H.bus) >= 0;
      auto& hp = p.houses[h];
      const auto before = previousDispatch(previous, H.id, 0);
      if (H.has_gei) {
        // Held where the previous plan had it in the interval just ended (else zero net
        // power), inside the house's range: that is the load the GFMs carry now. Not the
        // previous plan's later intervals: those were planned with its switching (a TG
        // resynchronized, islands merged) that a fallback does not do; on a default run
        // they asked the two GFMs for 59 and 66 kVA a phase once the TG was due. Not the
        // lower bound: every house's largest export at once is a step the GFMs cannot take.
        hp.picked_up[k] = live;
        const double want = before.value_or(0.0);
        hp.dispatch_kw[k] = live ? std::clamp(want, H.lower_kw[k], std::max(H.lower_kw[k], H.upper_kw[k])) : 0.0;
      } else {
        hp.picked_up[k] = live && H.picked_up_now;
        hp.dispatch_kw[k] = hp.picked_up[k] ? H.forecast_kw[k] : 0.0;
      }
      const int phases = static_cast<int>(std::count(H.phases.begin(), H.phases.end(), true));
      if (live && before && phases > 0) {
        auto& change = load_change_kw[islandOf(H.bus)];
        for (int ph = 0; ph < 3; ++ph)
          if (H.phases[static_cast<std::size_t>(ph)]) change[static_cast<std::size_t>(ph)] += (hp.dispatch_kw[k] - *before) / phases;
      }
    }
    // What the island's PVs take up: a rise in full (more PV lowers every phase); a fall only
    // as far as no phase's load on the GFMs rises (less PV raises all three phases by a third
    // each, and a single-phase house's fall lowers one: on a default run, taking up such falls
    // in full put a GFM phase 2-8 % over its rating).
    std::map<int, double> take_up_kw;
    for (const auto& [isl, change] : load_change_kw) {
      const double total = change[0] + change[1] + change[2];
      const double least_fall = -std::max({change[0], change[1], change[2]});
      take_up_kw[isl] = total >= 0.0 ? total : -std::min(-total, 3.0 * std::max(0.0, least_fall));
    }
    // PVs held at the previous plan's setpoint (within what the sun gives), then moved, in
    // order, to take up their island's load change: a house's range that moved under its
    // held dispatch is no step for the GFMs while the PVs can follow. (Released to the
    // full forecast instead, the curtailed PVs of a default run stepped a GFM 13.6 kW down
    // at 11:00: 3.3 Hz/s.)
    for (std::size_t i = 0; i < in.pvs.size(); ++i) {
      const int isl = islandOf(in.pvs[i].bus);
      if (isl < 0) continue;
      const double sun = std::max(0.0, in.pvs[i].forecast_kw[k]);
      const double held = std::clamp(previousPv(in.pvs[i].name).value_or(sun), 0.0, sun);
      const double kw = std::clamp(held + take_up_kw[isl], 0.0, sun);
      take_up_kw[isl] -= kw - held;
      p.pv_kw[i][k] = kw;
    }
  }
  return p;
}

std::vector<std::pair<int, double>> shiftedStart(const BlackStartInput& in, const BlackStartModel& model,
                                                 const BlackStartPlan& previous) {
  std::vector<std::pair<int, double>> start;
  const int n = in.horizon.n;
  if (previous.n < 1) return start;
  auto shifted = [&previous](const std::vector<bool>& v, int k) {
    const int j = std::min(k + 1, previous.n - 1);
    return static_cast<std::size_t>(j) < v.size() && v[static_cast<std::size_t>(j)];
  };
  auto indexOf = [](const std::vector<std::string>& names) {
    std::unordered_map<std::string, std::size_t> m;
    for (std::size_t i = 0; i < names.size(); ++i) m[names[i]] = i;
    return m;
  };
  const auto& net = in.network;
  const auto& ix = model.index;
  const auto& cols = model.milp.columns;
  // Values clipped to the new model's bounds (fixed past, TG schedule).
  auto clip = [&cols](int col, double v) { return std::clamp(v, cols[col].lb, cols[col].ub); };

  const auto blk_at = indexOf(previous.block_names);
  std::vector<std::vector<double>> yb(net.blocks.size(), std::vector<double>(n, 0.0));
  for (std::size_t b = 0; b < net.blocks.size(); ++b) {
    const auto it = blk_at.find(net.blocks[b].name);
    double prev = net.blocks[b].energized_now ? 1.0 : 0.0;
    for (int k = 0; k < n; ++k) {
      double v = it != blk_at.end() && shifted(previous.block_energized[it->second], k) ? 1.0 : 0.0;
      v = clip(ix.block_on[b][k], std::max(v, prev));
      yb[b][k] = v;
      prev = v;
      start.emplace_back(ix.block_on[b][k], v);
    }
  }
  const auto sw_at = indexOf(previous.switch_names);
  for (std::size_t s = 0; s < net.switches.size(); ++s) {
    const auto& sw = net.switches[s];
    const auto it = sw_at.find(sw.name);
    double prev = sw.closed_now ? 1.0 : 0.0;
    for (int k = 0; k < n; ++k) {
      double y = it != sw_at.end() && shifted(previous.switch_closed[it->second], k) ? 1.0 : 0.0;
      y = clip(ix.sw_closed[s][k], std::max(y, prev));
      const double c = y - prev;
      start.emplace_back(ix.sw_closed[s][k], y);
      start.emplace_back(ix.sw_closing[s][k], c);
      if (ix.ssw_sync[s][k] >= 0) {
        const double ya = k > 0 ? yb[sw.block_a][k - 1] : (net.blocks[sw.block_a].energized_now ? 1.0 : 0.0);
        const double ybb = k > 0 ? yb[sw.block_b][k - 1] : (net.blocks[sw.block_b].energized_now ? 1.0 : 0.0);
        start.emplace_back(ix.ssw_sync[s][k], c * ya * ybb);
      }
      prev = y;
    }
  }
  std::unordered_map<std::string, std::size_t> house_at;
  for (std::size_t h = 0; h < previous.houses.size(); ++h) house_at[previous.houses[h].id] = h;
  for (std::size_t h = 0; h < in.houses.size(); ++h) {
    if (in.houses[h].has_gei) continue;
    const auto it = house_at.find(in.houses[h].id);
    const int blk = net.buses[in.houses[h].bus].block;
    double prev = in.houses[h].picked_up_now ? 1.0 : 0.0;
    for (int k = 0; k < n; ++k) {
      double x = it != house_at.end() && shifted(previous.houses[it->second].picked_up, k) ? 1.0 : 0.0;
      x = std::min(std::max(x, prev), yb[blk][k]);
      x = clip(ix.house_on[h][k], x);
      start.emplace_back(ix.house_on[h][k], x);
      prev = x;
    }
  }
  const auto gfm_at = [&previous](const std::string& name) -> const GfmPlan* {
    for (const auto& g : previous.gfms)
      if (g.name == name) return &g;
    return nullptr;
  };
  for (std::size_t g = 0; g < in.gfms.size(); ++g) {
    const GfmPlan* gp = gfm_at(in.gfms[g].name);
    for (int k = 0; k < n; ++k) {
      const int j = std::min(k + 1, previous.n - 1);
      const bool used = gp != nullptr && static_cast<std::size_t>(j) < gp->shift_hz.size() &&
                        std::abs(gp->shift_hz[static_cast<std::size_t>(j)]) > 1e-9;
      start.emplace_back(ix.gfm[g].delta[k], used ? 1.0 : 0.0);
    }
  }
  return start;
}

}  // namespace gei::milp
