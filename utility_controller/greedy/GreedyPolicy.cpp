#include "utility_controller/greedy/GreedyPolicy.h"

#include <algorithm>
#include <set>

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

// Net kW a block's houses would draw in interval 1 at the baseline's dispatch.
double blockHouseLoadKw(const scenario::Scenario& s, int b, const std::map<int, state::FlexRange>& ranges) {
  double kw = 0;
  for (const auto& h : s.houses) {
    if (h.block != b) continue;
    auto it = ranges.find(h.id);
    if (it != ranges.end() && !it->second.lower_kw.empty()) kw += baselineDispatch(it->second)[0];
  }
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
  // PVs are curtailed to the houses' load (below), so they only relieve the GFMs.
  for (int b = 0; b < nb; ++b)
    if (energized[b]) load_kw[island[b]] += std::max(0.0, blockHouseLoadKw(s, b, ranges));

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
    const double extra = std::max(0.0, blockHouseLoadKw(s, to, ranges));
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

  // Serve every house in an energized block at the baseline dispatch (a passive house's
  // range is its forecast).
  std::map<int, double> island_house_kw;
  for (const auto& h : s.houses) {
    if (!energized[h.block]) continue;
    plan.served_houses.push_back(h.id);
    auto it = ranges.find(h.id);
    if (it == ranges.end()) continue;
    plan.dispatch_kw[h.id] = baselineDispatch(it->second);
    island_house_kw[island[h.block]] += plan.dispatch_kw[h.id][0];
  }
  std::sort(plan.served_houses.begin(), plan.served_houses.end());
  // PVs share the island's house load in proportion to their forecast, so that the GFMs
  // are never made to absorb a surplus (they would overfrequency and overcharge).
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
