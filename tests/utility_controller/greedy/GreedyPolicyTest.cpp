#include "utility_controller/greedy/GreedyPolicy.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "common/scenario/ScenarioLoader.h"

using gei::greedy::planGreedy;

namespace {
struct Fixture {
  gei::scenario::Scenario s = gei::scenario::loadScenario("data/scenarios/ieee123_blackstart.yaml");
  gei::state::GridSnapshot grid;
  std::map<int, gei::state::FlexRange> ranges;
  gei::greedy::PvForecast pv;
  Fixture() {
    grid.switch_closed.assign(s.switches.size(), false);
    grid.block_energized.assign(s.blocks.size(), false);
    grid.block_island.assign(s.blocks.size(), -1);
    for (size_t g = 0; g < s.gfms.size(); ++g) {
      grid.block_energized[s.gfms[g].block] = true;
      grid.block_island[s.gfms[g].block] = static_cast<int>(g);
      grid.gfms.push_back({s.gfms[g].name});
    }
    pv.assign(s.pvs.size(), std::vector<double>(12, 0.0));
  }
  void houseLoad(double kw) {
    for (const auto& h : s.houses) ranges[h.id] = {std::vector<double>(12, kw), std::vector<double>(12, kw + 1)};
  }
  bool closes(const gei::state::PlanDecision& p, const std::string& sw) {
    return std::find(p.close_switches.begin(), p.close_switches.end(), sw) != p.close_switches.end();
  }
};
// Houses of `block` the plan serves.
int servedIn(const Fixture& f, const gei::state::PlanDecision& p, const std::string& block) {
  int n = 0;
  for (int id : p.served_houses)
    if (f.s.house(id)->block == f.s.blockIndex(block)) ++n;
  return n;
}
size_t switchNamed(const Fixture& f, const std::string& name) {
  for (size_t i = 0; i < f.s.switches.size(); ++i)
    if (f.s.switches[i].name == name) return i;
  return f.s.switches.size();
}
}  // namespace

TEST(greedy_Policy, FirstStepClosesTheEswsNextToTheGfms) {
  Fixture f;
  f.houseLoad(0.2);  // B4 has 14 houses: a 2.8 kW step, 0.7 Hz/s on 24.5 kVA (limit 1.94 with the margin)
  const auto p = planGreedy(f.s, f.grid, f.ranges, f.pv);
  EXPECT_TRUE(f.closes(p, "S5"));
  EXPECT_TRUE(f.closes(p, "S13"));
  EXPECT_EQ(p.close_switches.size(), 2u);
  EXPECT_EQ(servedIn(f, p, "B4"), 14);
  // Houses of B4 are served at their lower bound.
  ASSERT_TRUE(p.dispatch_kw.count(38));
  EXPECT_DOUBLE_EQ(p.dispatch_kw.at(38)[0], 0.2);
}

// The safe baseline: B4's 14 houses at 0.5 kW (7 kW) fit in BESS1's rating, but all at
// once, with the stated mismatch (every house is GEI: mpc.mismatch_base_kw, 1 kW), the
// step's RoCoF breaks the 1.94 Hz/s the MPC's margin allows (7.92 kW of step with its
// mismatch, 60 x 7.92 / (2 x 5 x 24.5)): the block is energized and its houses come in
// only while the step and its mismatch stay within it (13 houses: 6.5 + 1 kW, without the
// GEI houses' residual). With it stated (mpc.gei_residual_kw 0.05 kW, as measured:
// 3 x 0.05 x sqrt(n)), 12 (6 + 1 + 0.52 kW; 13: 8.04 kW). A source of twice the inertia
// takes them all.
TEST(greedy_Policy, HousesWhoseStepBreaksTheRocofWait) {
  Fixture f;
  f.houseLoad(0.5);
  f.s.mpc.gei_residual_kw = 0.0;
  auto p = planGreedy(f.s, f.grid, f.ranges, f.pv);
  EXPECT_TRUE(f.closes(p, "S5"));
  EXPECT_EQ(servedIn(f, p, "B4"), 13);
  f.s.mpc.gei_residual_kw = 0.05;
  EXPECT_EQ(servedIn(f, planGreedy(f.s, f.grid, f.ranges, f.pv), "B4"), 12);
  f.s.mpc.gei_residual_kw = 0.0;
  for (auto& g : f.s.gfms) g.inertia_h_s *= 2.0;
  p = planGreedy(f.s, f.grid, f.ranges, f.pv);
  EXPECT_EQ(servedIn(f, p, "B4"), 14);
}

// The network's losses are in the GFM's output but not in the houses' sum: the step
// counts from the output less them. BESS1 putting out 1.5 kW, all of it losses, takes
// B4's 14 houses at 0.5 kW in as from rest (13, as above); taken for load already served,
// the same 1.5 kW would let all 14 in at once.
TEST(greedy_Policy, TheStepCountsFromTheOutputLessItsLosses) {
  Fixture f;
  f.houseLoad(0.5);
  f.s.mpc.gei_residual_kw = 0.0;
  f.grid.gfms[0].p_kw = 1.5;
  f.grid.gfms[0].loss_kw = 1.5;
  EXPECT_EQ(servedIn(f, planGreedy(f.s, f.grid, f.ranges, f.pv), "B4"), 13);
  f.grid.gfms[0].loss_kw = 0.0;
  EXPECT_EQ(servedIn(f, planGreedy(f.s, f.grid, f.ranges, f.pv), "B4"), 14);
}

// 5 kW houses: one fits every limit (1.2 Hz/s, a phase of BESS1 at 5 of 6.9 kW), a second
// would not; the houses served stay served at the next step.
TEST(greedy_Policy, HousesBeyondCapacityWait) {
  Fixture f;
  f.houseLoad(5.0);  // 14 houses x 5 kW in B4 >> 24.5 kVA
  const auto p = planGreedy(f.s, f.grid, f.ranges, f.pv);
  EXPECT_EQ(servedIn(f, p, "B4"), 1);
  f.grid.switch_closed[switchNamed(f, "S5")] = true;
  f.grid.block_energized[static_cast<size_t>(f.s.blockIndex("B4"))] = true;
  f.grid.block_island[static_cast<size_t>(f.s.blockIndex("B4"))] = f.grid.block_island[static_cast<size_t>(f.s.blockIndex("G1"))];
  f.grid.served_houses = p.served_houses;
  f.grid.gfms[0].p_kw = 5.0;
  const auto next = planGreedy(f.s, f.grid, f.ranges, f.pv);
  for (int id : p.served_houses)
    EXPECT_TRUE(std::binary_search(next.served_houses.begin(), next.served_houses.end(), id)) << id;
}

TEST(greedy_Policy, NeverClosesAnEswBetweenEnergizedBlocks) {
  Fixture f;
  f.houseLoad(0.0);
  f.grid.block_energized.assign(f.s.blocks.size(), true);
  for (auto& i : f.grid.block_island) i = 0;
  const auto p = planGreedy(f.s, f.grid, f.ranges, f.pv);
  for (const auto& sw : p.close_switches)
    for (const auto& w : f.s.switches)
      if (w.name == sw) {
        EXPECT_EQ(w.type, gei::scenario::SwitchType::kSsw) << sw;
      }
}

TEST(greedy_Policy, MergesIslandsAndRejoinsTheTgOnlyWhenAvailable) {
  Fixture f;
  f.houseLoad(0.0);
  for (size_t b = 0; b < f.s.blocks.size(); ++b) {
    const auto& n = f.s.blocks[b].name;
    if (n == "TG") continue;
    f.grid.block_energized[b] = true;
    f.grid.block_island[b] = (n == "B6" || n == "B5" || n == "B9" || n == "B8" || n == "B10" || n == "B11" ||
                              n == "G2" || n == "B7")
                                 ? 1
                                 : 0;
  }
  auto p = planGreedy(f.s, f.grid, f.ranges, f.pv);
  EXPECT_TRUE(f.closes(p, "S7"));
  EXPECT_FALSE(f.closes(p, "S14"));
  f.grid.tg_available = true;
  f.grid.block_energized[f.s.blockIndex("TG")] = true;
  f.grid.block_island[f.s.blockIndex("TG")] = 2;
  p = planGreedy(f.s, f.grid, f.ranges, f.pv);
  EXPECT_TRUE(f.closes(p, "S14"));
  // Bringing the feeder to the TG's 60 Hz.
  for (const auto& g : p.gfms) EXPECT_NEAR(g.f_shift_hz, 0.0, 1e-9);  // no load: droop is at 60 Hz
}
