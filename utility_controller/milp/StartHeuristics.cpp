#include "utility_controller/milp/StartHeuristics.h"

#include <algorithm>
#include <deque>

namespace gei::milp {

namespace {

// Integer columns from block and switch schedules [entity][k-1]; closing and
// synchronization binaries derived; passive houses as now; delta = 0.
MipStart fromSchedules(const BlackStartInput& in, const BlackStartModel& model,
                       const std::vector<std::vector<double>>& yb, const std::vector<std::vector<double>>& ys,
                       const std::vector<int>& pickup_from = {}) {
  MipStart start;
  const auto& net = in.network;
  const auto& ix = model.index;
  const auto& cols = model.milp.columns;
  const int n = in.horizon.n;
  auto put = [&](int col, double v) { start.emplace_back(col, std::clamp(v, cols[col].lb, cols[col].ub)); };
  for (std::size_t b = 0; b < net.blocks.size(); ++b)
    for (int k = 0; k < n; ++k) put(ix.block_on[b][k], yb[b][k]);
  for (std::size_t s = 0; s < net.switches.size(); ++s) {
    const auto& sw = net.switches[s];
    double prev = sw.closed_now ? 1.0 : 0.0;
    for (int k = 0; k < n; ++k) {
      const double y = ys[s][k];
      put(ix.sw_closed[s][k], y);
      put(ix.sw_closing[s][k], y - prev);
      if (ix.ssw_sync[s][k] >= 0) put(ix.ssw_sync[s][k], 0.0);
      prev = y;
    }
  }
  for (std::size_t h = 0; h < in.houses.size(); ++h)
    if (!in.houses[h].has_gei)
      for (int k = 0; k < n; ++k) {
        const bool up = in.houses[h].picked_up_now || (h < pickup_from.size() && k >= pickup_from[h]);
        put(ix.house_on[h][k], up ? 1.0 : 0.0);
      }
  for (const auto& g : ix.gfm)
    for (int k = 0; k < n; ++k) put(g.delta[k], 0.0);
  return start;
}

}  // namespace

MipStart holdStart(const BlackStartInput& in, const BlackStartModel& model) {
  const auto& net = in.network;
  const int n = in.horizon.n;
  const int tg = tgBlock(in);
  std::vector<std::vector<double>> yb(net.blocks.size()), ys(net.switches.size());
  for (std::size_t b = 0; b < net.blocks.size(); ++b)
    yb[b].assign(n, net.blocks[b].energized_now ? 1.0 : 0.0);
  if (tg >= 0)
    for (int k = 0; k < n; ++k) yb[tg][k] = in.tg.available[k] ? 1.0 : 0.0;
  for (std::size_t s = 0; s < net.switches.size(); ++s) ys[s].assign(n, net.switches[s].closed_now ? 1.0 : 0.0);
  return fromSchedules(in, model, yb, ys);
}

MipStart greedyStart(const BlackStartInput& in, const BlackStartModel& model) {
  const auto& net = in.network;
  const int n = in.horizon.n;
  const int tg = tgBlock(in);
  const auto src = sourceBlocks(in);
  // Interval index (0-based) from which each block is energized; n = never.
  std::vector<int> on_from(net.blocks.size(), n);
  std::deque<int> queue;
  for (std::size_t b = 0; b < net.blocks.size(); ++b) {
    if (net.blocks[b].energized_now) {
      on_from[b] = 0;
      queue.push_back(static_cast<int>(b));
    } else if (src[b]) {
      on_from[b] = 0;  // the GFM starts in interval 1
      queue.push_back(static_cast<int>(b));
    }
  }
  std::vector<int> close_at(net.switches.size(), n);
  for (std::size_t s = 0; s < net.switches.size(); ++s)
    if (net.switches[s].closed_now) close_at[s] = 0;
  while (!queue.empty()) {
    const int b = queue.front();
    queue.pop_front();
    for (std::size_t s = 0; s < net.switches.size(); ++s) {
      const auto& sw = net.switches[s];
      if (sw.kind != SwitchKind::Esw || close_at[s] < n) continue;
      const int other = sw.block_a == b ? sw.block_b : (sw.block_b == b ? sw.block_a : -1);
      if (other < 0 || other == tg || on_from[other] < n) continue;
      // b must have been live one interval before the switch closes (ESW_1).
      const int k = std::max(on_from[b] + 1, net.blocks[b].energized_now ? 0 : 1);
      if (k >= n) continue;
      close_at[s] = k;
      on_from[other] = k;
      queue.push_back(other);
    }
  }
  // Passive pickups: per island, new load per interval within 70 % of the
  // tighter of the RoCoF and nadir step limits, total load within 70 % of the
  // GFMs' QSS/rating limit, and energy within the batteries' (PV ignored).
  std::vector<int> pickup_from(in.houses.size(), n);
  {
    const int nb = static_cast<int>(net.blocks.size());
    std::vector<int> island_of(net.blocks.size(), -1);
    for (int b = 0; b < nb; ++b)
      if (on_from[b] < n) island_of[b] = net.blocks[b].energized_now ? net.blocks[b].island_now : nb + b;
    // Roots first, then BFS children inherit (close_at orders them).
    for (int pass = 0; pass < nb; ++pass)
      for (std::size_t s = 0; s < net.switches.size(); ++s) {
        if (close_at[s] >= n || net.switches[s].closed_now) continue;
        const int a = net.switches[s].block_a, b = net.switches[s].block_b;
        const int parent = on_from[a] < on_from[b] ? a : b, child = parent == a ? b : a;
        if (island_of[parent] >= 0 && (!net.blocks[child].energized_now)) island_of[child] = island_of[parent];
      }
    struct Budget { double step_kw = 0, cap_kw = 0, load_kw = 0, energy_kwh = 0; };
    std::vector<Budget> budget(2 * net.blocks.size() + 1);
    auto key = [&](int island) { return static_cast<std::size_t>(std::clamp(island, 0, 2 * nb)); };
    for (const auto& g : in.gfms) {
      const int b = net.buses[g.bus].block;
      if (island_of[b] < 0) continue;
      auto& u = budget[key(island_of[b])];
      const double dk = g.damping_pu + g.droop_pu;
      u.step_kw += 0.7 * std::min(g.rocof_max_hz_per_s * 2.0 * g.h_s * g.s_rated_kva / g.f_nom_hz,
                                  g.nadir_max_dev_hz * g.s_rated_kva * dk / (g.f_nom_hz * (1.0 + g.gamma)));
      u.cap_kw += 0.7 * std::min(0.95 * g.s_rated_kva, g.qss_max_dev_hz * g.s_rated_kva * dk / g.f_nom_hz);
      u.load_kw += std::max(0.0, g.p_now_kw);
      u.energy_kwh += g.e_now_kwh;
    }
    const double dt_h = static_cast<double>(in.horizon.dt_s) / 3600.0;
    for (int k = 0; k < n; ++k) {
      std::vector<double> added(budget.size(), 0.0);
      for (std::size_t h = 0; h < in.houses.size(); ++h) {
        const auto& H = in.houses[h];
        const int b = net.buses[H.bus].block;
        if (island_of[b] < 0 || on_from[b] > k) continue;
        auto& u = budget[key(island_of[b])];
        double step = 0.0;
        if (H.has_gei) {
          if (on_from[b] == k) step = std::max(0.0, H.lower_kw[k]);  // energized now: its floor
        } else if (!H.picked_up_now && pickup_from[h] == n) {
          step = *std::max_element(H.forecast_kw.begin(), H.forecast_kw.end());
          const double energy = step * dt_h * (n - k);
          if (added[key(island_of[b])] + step > u.step_kw || u.load_kw + step > u.cap_kw || energy > u.energy_kwh)
            continue;
          pickup_from[h] = k;
          u.energy_kwh -= energy;
        }
        added[key(island_of[b])] += step;
        u.load_kw += step;
      }
    }
  }
  std::vector<std::vector<double>> yb(net.blocks.size()), ys(net.switches.size());
  for (std::size_t b = 0; b < net.blocks.size(); ++b) {
    yb[b].assign(n, 0.0);
    for (int k = on_from[b]; k < n; ++k) yb[b][k] = 1.0;
  }
  if (tg >= 0)
    for (int k = 0; k < n; ++k) yb[tg][k] = in.tg.available[k] ? 1.0 : 0.0;
  for (std::size_t s = 0; s < net.switches.size(); ++s) {
    ys[s].assign(n, 0.0);
    for (int k = close_at[s]; k < n; ++k) ys[s][k] = 1.0;
  }
  return fromSchedules(in, model, yb, ys, pickup_from);
}

}  // namespace gei::milp
