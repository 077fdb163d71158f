#include "utility_controller/milp/StartHeuristics.h"

#include <algorithm>
#include <deque>

namespace gei::milp {

namespace {

// Integer columns from block and switch schedules [entity][k-1]; closing and
// synchronization binaries derived; passive houses as now; delta = 0.
MipStart fromSchedules(const BlackStartInput& in, const BlackStartModel& model,
                       const std::vector<std::vector<double>>& yb, const std::vector<std::vector<double>>& ys) {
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
      for (int k = 0; k < n; ++k) put(ix.house_on[h][k], in.houses[h].picked_up_now ? 1.0 : 0.0);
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
  return fromSchedules(in, model, yb, ys);
}

}  // namespace gei::milp
