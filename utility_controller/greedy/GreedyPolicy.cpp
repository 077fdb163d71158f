#include "utility_controller/greedy/GreedyPolicy.h"

#include <algorithm>
#include <set>

namespace gei::greedy {

using scenario::SwitchType;

namespace {

// Net kW a block would draw in interval 1 if all its houses were served at their
// lower bounds, less its PVs.
double blockNetLoadKw(const scenario::Scenario& s, int b, const std::map<int, state::FlexRange>& ranges,
                      const PvForecast& pv) {
  double kw = 0;
  for (const auto& h : s.houses) {
    if (h.block != b) continue;
    auto it = ranges.find(h.id);
    if (it != ranges.end() && !it->second.lower_kw.empty()) kw += it->second.lower_kw[0];
  }
  for (size_t i = 0; i < s.pvs.size(); ++i)
    if (s.pvs[i].block == b && !pv[i].empty()) kw -= pv[i][0];
  return kw;
}

}  // namespace

state::PlanDecision planGreedy(const scenario::Scenario& s, const state::GridSnapshot& grid,
                               const std::map<int, state::FlexRange>& ranges,
                               const PvForecast& pv, const GreedyOptions& options) {
  state::PlanDecision plan;
  const int nb = static_cast<int>(s.blocks.size());
  std::vector<bool> energized = grid.block_energized;
  std::vector<int> island = grid.block_island;

  // Capacity and present load per island.
  std::map<int, double> capacity_kw, load_kw;
  for (size_t g = 0; g < s.gfms.size(); ++g) {
    const int isl = island[s.gfms[g].block];
    if (isl >= 0) capacity_kw[isl] += s.gfms[g].s_rated_kva * options.capacity_margin;
  }
  if (grid.tg_connected && island[s.tg.block] >= 0)
    capacity_kw[island[s.tg.block]] += s.tg.s_rated_kva * options.capacity_margin;
  for (int b = 0; b < nb; ++b)
    if (energized[b]) load_kw[island[b]] += blockNetLoadKw(s, b, ranges, pv);

  // Expand each island by ESWs from blocks energized at the start of the step
  // (ESW_1 looks at the previous step's states), in switch order.
  const std::vector<bool> energized_at_start = energized;
  for (size_t i = 0; i < s.switches.size(); ++i) {
    const auto& w = s.switches[i];
    if (grid.switch_closed[i] || w.type != SwitchType::kEsw) continue;
    int from = -1, to = -1;
    if (energized_at_start[w.block_a] && !energized[w.block_b]) from = w.block_a, to = w.block_b;
    if (energized_at_start[w.block_b] && !energized[w.block_a]) from = w.block_b, to = w.block_a;
    if (from < 0 || to == s.tg.block) continue;
    const int isl = island[from];
    const double extra = blockNetLoadKw(s, to, ranges, pv);
    if (load_kw[isl] + extra > capacity_kw[isl]) continue;
    load_kw[isl] += extra;
    energized[to] = true;
    island[to] = isl;
    plan.close_switches.push_back(w.name);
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
  }

  // Serve every house in an energized block: GEI houses at their lower trajectory,
  // passive houses at their (degenerate) forecast.
  for (const auto& h : s.houses) {
    if (!energized[h.block]) continue;
    plan.served_houses.push_back(h.id);
    auto it = ranges.find(h.id);
    if (it != ranges.end()) plan.dispatch_kw[h.id] = it->second.lower_kw;
  }
  std::sort(plan.served_houses.begin(), plan.served_houses.end());
  for (size_t i = 0; i < s.pvs.size(); ++i)
    plan.pv_max_kw[s.pvs[i].name] = s.pvs[i].p_rated_kw;
  return plan;
}

}  // namespace gei::greedy
