// What the MPC plans for a house grid_sim serves but that sent no range (MpcPolicy.h).
#include <gtest/gtest.h>

#include <spdlog/spdlog.h>

#include "common/io/Checkpoint.h"
#include "common/scenario/ScenarioLoader.h"
#include "utility_controller/milp/BlackStartJson.h"
#include "utility_controller/mpc/MpcPolicy.h"

namespace gei::mpc {
namespace {

// A previous plan made at 09:00 that serves house 5 at 1, 2, 3, ... kW.
milp::BlackStartPlan previousPlan(int n) {
  milp::BlackStartPlan p;
  p.n = n;
  p.dt_s = 900;
  p.t0_s = 9 * 3600;
  milp::HousePlan h;
  h.id = "5";
  h.has_gei = true;
  for (int j = 0; j < n; ++j) {
    h.dispatch_kw.push_back(1.0 + j);
    h.picked_up.push_back(true);
    h.shed_kw.push_back(0.0);
  }
  p.houses.push_back(h);
  return p;
}

TEST(mpc_policy, HeldRangeIsThePreviousDispatchRealigned) {
  const auto prev = previousPlan(4);
  const auto r = heldRange(prev, "5", 9 * 3600 + 900, 4);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->lower_kw, (std::vector<double>{2, 3, 4, 4}));  // past the end: the last interval again
  EXPECT_EQ(r->upper_kw, r->lower_kw);
  EXPECT_FALSE(heldRange(prev, "6", 9 * 3600 + 900, 4).has_value());
  EXPECT_FALSE(heldRange(prev, "5", 9 * 3600 - 900, 4).has_value());  // a plan from the future
}

// The failure this guards against: a served house whose range the utility does not hear was
// left out of the plan, grid_sim dropped it, and the unplanned load step broke RoCoF.
TEST(mpc_policy, AServedHouseWithoutARangeIsPlannedAtItsPreviousDispatch) {
  const auto s = scenario::loadScenario("data/scenarios/ieee123_blackstart.yaml");
  MpcPolicy policy(s, {}, spdlog::default_logger());
  io::CheckpointWriter w;
  w.put("mpc.has_previous", true);
  w.put("mpc.previous_plan", milp::planToJson(previousPlan(s.horizon)).dump());
  policy.restoreCheckpoint(io::CheckpointReader::parse(w.text(), "test"));

  state::GridSnapshot grid;
  grid.step = 1;
  grid.time_s = 9 * 3600 + 900;
  grid.switch_closed.assign(s.switches.size(), false);
  grid.block_energized.assign(s.blocks.size(), false);
  grid.block_island.assign(s.blocks.size(), -1);
  grid.served_houses = {5};
  const std::map<int, state::FlexRange> ranges;  // nobody heard
  const std::vector<std::vector<double>> pv(s.pvs.size(), std::vector<double>(s.horizon, 0.0));
  const auto in = policy.buildInput(grid, ranges, pv);
  ASSERT_EQ(in.houses.size(), 1u) << "only the served house is planned for";
  const auto& h = in.houses[0];
  EXPECT_EQ(h.id, "5");
  EXPECT_TRUE(h.picked_up_now);
  ASSERT_EQ(static_cast<int>(h.lower_kw.size()), s.horizon);
  EXPECT_DOUBLE_EQ(h.lower_kw[0], 2.0);
  EXPECT_DOUBLE_EQ(h.upper_kw[0], 2.0);

  // Without a previous plan there is nothing to hold it at: it is left out, as before.
  MpcPolicy fresh(s, {}, spdlog::default_logger());
  EXPECT_TRUE(fresh.buildInput(grid, ranges, pv).houses.empty());
}

}  // namespace
}  // namespace gei::mpc
