// The two-stage solve: the block-level model (every block one bus) is a relaxation of the
// full model, and the plan planStep returns from it is always feasible for the full
// network, with a bound that holds for the full model.
#include <gtest/gtest.h>

#include "common/dynamics/VsgResponse.h"

#include <algorithm>
#include <cmath>

#include "tests/utility_controller/milp/SmallFeeder.h"
#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/BlackStartPlanner.h"
#include "utility_controller/milp/BlockReduction.h"

namespace gei::milp {
namespace {

using test::SmallFeeder;

// G (live) --S1-- B1 (bus 1 -- line -- bus 2) ; one GEI house at bus 2 that would take
// more than the GFM can deliver through the line when its resistance is high.
SmallFeeder lineFeeder(double r_ohm) {
  SmallFeeder f(4);
  const int g = f.block("G", true, 0), b1 = f.block("B1");
  const int ng = f.bus("g", g, true), n1 = f.bus("1", b1), n2 = f.bus("2", b1);
  f.sw("S1", SwitchKind::Esw, ng, n1);
  f.line(n1, n2, r_ohm, 0.0);
  f.gfm("BESS1", ng, 30.0, 100.0);
  f.geiHouse("h", n2, 0.0, 25.0);
  return f;
}

bool logMentions(const StepResult& r, const std::string& what) {
  return std::any_of(r.log.begin(), r.log.end(), [&](const std::string& l) { return l.find(what) != std::string::npos; });
}

TEST(milp_two_stage, CollapsedNetworkHasOneBusPerBlockAndOnlySwitchLines) {
  auto f = lineFeeder(0.1);
  const BlackStartInput c = collapseToBlocks(f.in);
  ASSERT_EQ(c.network.buses.size(), f.in.network.blocks.size());
  ASSERT_EQ(c.network.lines.size(), 1u);
  EXPECT_EQ(c.network.lines[0].switch_index, 0);
  EXPECT_EQ(c.network.buses[c.gfms[0].bus].block, 0);
  EXPECT_EQ(c.network.buses[c.houses[0].bus].block, 1);
  EXPECT_TRUE(validate(c).empty());
}

TEST(milp_two_stage, SameOptimumWhenTheNetworkDoesNotBind) {
  auto f = lineFeeder(0.1);
  const auto two = planStep(f.in);
  f.in.options.block_first = false;
  const auto full = planStep(f.in);
  ASSERT_EQ(two.outcome.status, SolveStatus::Optimal) << two.log.front();
  ASSERT_EQ(full.outcome.status, SolveStatus::Optimal) << full.log.front();
  EXPECT_NEAR(two.outcome.objective, full.outcome.objective, 1e-4 * full.outcome.objective);
  EXPECT_TRUE(logMentions(two, "block-level decisions"));
  EXPECT_LE(two.outcome.max_violation, 1e-5);
}

TEST(milp_two_stage, BindingVoltageFallsBackToTheFullModel) {
  auto f = lineFeeder(100.0);  // the drop, not the GFM, limits the house
  const BlackStartInput c = collapseToBlocks(f.in);
  auto relaxed = f.in;
  relaxed.options.block_first = false;
  auto collapsed = c;
  collapsed.options.block_first = false;
  const auto full = planStep(relaxed);
  const auto block = planStep(collapsed);
  ASSERT_EQ(full.outcome.status, SolveStatus::Optimal) << full.log.front();
  ASSERT_EQ(block.outcome.status, SolveStatus::Optimal) << block.log.front();
  // A relaxation: the collapsed optimum is above the full one, here by far.
  EXPECT_GT(block.outcome.objective, 1.1 * full.outcome.objective);

  const auto two = planStep(f.in);
  ASSERT_EQ(two.outcome.status, SolveStatus::Optimal) << two.log.front();
  EXPECT_TRUE(logMentions(two, "solving the full model"));
  EXPECT_NEAR(two.outcome.objective, full.outcome.objective, 1e-4 * full.outcome.objective);
  EXPECT_LE(two.outcome.max_violation, 1e-5);
}

TEST(milp_two_stage, AcceptedPlanReportsItsGapAgainstTheBlockBoundOrTheSwitchingBound) {
  auto f = lineFeeder(100.0);
  f.in.options.accept_gap = 1.0;  // accept the network-checked plan whatever it costs
  f.in.options.bound_time_s = 0.0;  // no time for the switching bound: the block level's
  const auto two = planStep(f.in);
  ASSERT_TRUE(two.outcome.hasSolution()) << two.log.front();
  EXPECT_TRUE(logMentions(two, "block-level decisions"));
  auto full_in = f.in;
  full_in.options.block_first = false;
  const auto full = planStep(full_in);
  // Feasible for the full network, not better than its optimum, and the bound holds.
  EXPECT_LE(two.outcome.max_violation, 1e-5);
  EXPECT_LE(two.outcome.objective, full.outcome.objective + 1e-6);
  EXPECT_GE(two.outcome.best_bound, full.outcome.objective - 1e-6);
  EXPECT_GT(two.outcome.gap, 0.05);  // the block level misses the line's voltage drop
  EXPECT_EQ(two.outcome.status, SolveStatus::Feasible);
  // With the switching bound (the full network's LP, branching on the switches): still
  // valid, and here it proves the accepted plan within rel_gap.
  f.in.options.bound_time_s = 30.0;
  const auto bounded = planStep(f.in);
  ASSERT_TRUE(bounded.outcome.hasSolution()) << bounded.log.front();
  EXPECT_NEAR(bounded.outcome.objective, two.outcome.objective, 1e-6);
  EXPECT_GE(bounded.outcome.best_bound, full.outcome.objective - 1e-6);
  EXPECT_LT(bounded.outcome.best_bound, two.outcome.best_bound);
  EXPECT_LE(bounded.outcome.gap, f.in.options.rel_gap);
  EXPECT_EQ(bounded.outcome.status, SolveStatus::Optimal);
  EXPECT_TRUE(logMentions(bounded, "switching bound"));
}

TEST(milp_two_stage, WithoutTimeForTheFullMilpTheBestCheckedStartIsThePlan) {
  auto f = lineFeeder(100.0);  // the network check fails: the full MILP would run
  f.in.options.min_full_milp_s = 1e6;  // ... but never has the time
  const auto r = planStep(f.in);
  ASSERT_TRUE(r.outcome.hasSolution()) << r.log.front();
  EXPECT_EQ(r.outcome.status, SolveStatus::TimeLimit);
  EXPECT_TRUE(logMentions(r, "less than min_full_milp_s")) << r.log.front();
  EXPECT_EQ(r.outcome.nodes, 0);
  // Still a plan of the full model: feasible, with the block level's bound.
  EXPECT_LE(r.outcome.max_violation, 1e-5);
  f.in.options.block_first = false;
  f.in.options.min_full_milp_s = 0.0;
  const auto full = planStep(f.in);
  EXPECT_LE(r.outcome.objective, full.outcome.objective + 1e-6);
  EXPECT_GE(r.outcome.best_bound, full.outcome.objective - 1e-6);
  EXPECT_EQ(r.plan.source, PlanSource::Milp);
}

TEST(milp_two_stage, NegativeBoundTimeIsRejected) {
  auto f = lineFeeder(0.1);
  f.in.options.bound_time_s = -1.0;
  const auto problems = validate(f.in);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find("bound_time_s"), std::string::npos) << problems.front();
}

TEST(milp_two_stage, NegativeMinFullMilpTimeIsRejected) {
  auto f = lineFeeder(0.1);
  f.in.options.min_full_milp_s = -1.0;
  const auto problems = validate(f.in);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find("min_full_milp_s"), std::string::npos) << problems.front();
}

}  // namespace
}  // namespace gei::milp

namespace gei::milp {
namespace {

// The planning margin on GFM ratings: the plan never uses more than the fraction given.
TEST(milp_margin, CapacityFractionCapsEveryGfmPhase) {
  auto f = lineFeeder(0.1);  // a 30 kVA GFM, a house that would take 25 kW
  f.in.options.capacity_fraction = 0.6;
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal) << r.log.front();
  double most = 0.0;
  for (int p = 0; p < 3; ++p)
    for (int k = 0; k < f.n(); ++k) {
      const double s = std::hypot(r.plan.gfms[0].p_kw[p][k], r.plan.gfms[0].q_kvar[p][k]);
      EXPECT_LE(s, 0.6 * 30.0 / 3.0 + 1e-6) << "phase " << p << " k " << k + 1;
      most = std::max(most, s);
    }
  EXPECT_GT(most, 0.9 * 0.6 * 10.0);  // the cap binds: the house wants more
}

}  // namespace
}  // namespace gei::milp

namespace gei::milp {
namespace {

// block_weight_kwh: a block that adds no energy (its house's range is [0, 0] and the
// GFM is already at its limit elsewhere) is still energized as soon as it can be.
TEST(milp_objective, BlockWeightEnergizesBlocksThatAddNoEnergy) {
  SmallFeeder f(4);
  const int g = f.block("G", true, 0), b1 = f.block("B1"), b2 = f.block("B2");
  const int ng = f.bus("g", g, true), n1 = f.bus("1", b1), n2 = f.bus("2", b2);
  f.sw("S1", SwitchKind::Esw, ng, n1);
  f.sw("S2", SwitchKind::Esw, n1, n2);
  f.gfm("BESS1", ng, 30.0, 100.0);
  f.geiHouse("busy", n1, 0.0, 50.0);  // takes all the GFM has
  f.geiHouse("idle", n2, 0.0, 0.0);   // nothing to restore in B2
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal) << r.log.front();
  EXPECT_TRUE(r.plan.block_energized[b1][0]);
  EXPECT_TRUE(r.plan.block_energized[b2][1]);  // one block per interval behind B1
  EXPECT_NEAR(r.plan.objective - r.plan.servedEnergyKwh(), f.in.options.block_weight_kwh * (4 + 3), 1e-6);
}

}  // namespace
}  // namespace gei::milp

namespace gei::milp {
namespace {

// The absolute frequency band: a step that starts from a low frequency may dip only to f_min.
TEST(milp_margin, NadirStaysInsideTheAbsoluteBand) {
  auto total = [](const BlackStartPlan& p, int k) {
    return p.gfms[0].p_kw[0][k] + p.gfms[0].p_kw[1][k] + p.gfms[0].p_kw[2][k];
  };
  auto f = lineFeeder(0.1);
  f.in.gfms[0].f_now_hz = 59.7;
  const auto free = planStep(f.in);
  ASSERT_EQ(free.outcome.status, SolveStatus::Optimal) << free.log.front();
  f.in.gfms[0].f_min_hz = 59.5;
  f.in.gfms[0].f_max_hz = 60.5;
  f.in.gfms[0].syn_min_hz = f.in.gfms[0].syn_max_hz = 0.0;  // no shift to lift the frequency
  const auto banded = planStep(f.in);
  ASSERT_EQ(banded.outcome.status, SolveStatus::Optimal) << banded.log.front();
  const auto& G = f.in.gfms[0];
  // The nadir per kW of the GFM's VSG (the rows' closed form, VsgResponse.h); the rows are
  // conservative by a few per cent of it, never optimistic.
  const dynamics::VsgParams vsg{G.s_rated_kva, G.h_s, G.damping_pu, G.droop_pu, G.governor_tau_s};
  const double per_kw = -dynamics::VsgResponse(vsg, 1.0, 0.0).lowestHz();
  const double step_max = (59.7 - 59.5) / per_kw;  // kW the first interval may add
  EXPECT_GT(total(free.plan, 0), step_max + 1.0);
  EXPECT_LE(total(banded.plan, 0), step_max + 1e-4);  // state_tolerance on the k = 1 rows
  EXPECT_GE(total(banded.plan, 0), 0.9 * step_max);
  EXPECT_GE(banded.plan.gfms[0].f_hz[0], 59.5 - 1e-9);

  // A shift may lift it: the band then holds with the shift's step counted.
  f.in.gfms[0].syn_min_hz = -0.5;
  f.in.gfms[0].syn_max_hz = 0.5;
  const auto shifted = planStep(f.in);
  ASSERT_EQ(shifted.outcome.status, SolveStatus::Optimal) << shifted.log.front();
  const dynamics::VsgResponse both(vsg, total(shifted.plan, 0), shifted.plan.gfms[0].shift_hz[0]);
  EXPECT_GE(59.7 + both.lowestHz(), 59.5 - 1e-6);
  EXPECT_GT(total(shifted.plan, 0), step_max + 1.0);  // the shift bought a larger step
}

}  // namespace
}  // namespace gei::milp

namespace gei::milp {
namespace {

// G (live) --S1-- B1: a passive house "near" at the switch and a larger one "far" behind a
// long line whose drop the voltage limit cannot take. The block level (no voltages) picks
// both up; on the network only the near one fits.
test::SmallFeeder pickupFeeder(double r_far_ohm) {
  test::SmallFeeder f(4);
  const int g = f.block("G", true, 0), b1 = f.block("B1");
  const int ng = f.bus("g", g, true), n1 = f.bus("1", b1), n2 = f.bus("2", b1);
  f.sw("S1", SwitchKind::Esw, ng, n1);
  f.line(n1, n2, r_far_ohm, 0.0);
  f.gfm("BESS1", ng, 30.0, 100.0);
  f.passiveHouse("near", n1, 4.0);
  f.passiveHouse("far", n2, 5.0);
  return f;
}

TEST(milp_two_stage, PickupsAreChosenOnTheNetworkWhenTheBlockLevelsDoNotFit) {
  auto f = pickupFeeder(1000.0);
  auto full_in = f.in;
  full_in.options.block_first = false;
  const auto full = planStep(full_in);
  ASSERT_EQ(full.outcome.status, SolveStatus::Optimal) << full.log.front();
  auto block_in = collapseToBlocks(f.in);
  block_in.options.block_first = false;
  const auto block = planStep(block_in);
  ASSERT_EQ(block.outcome.status, SolveStatus::Optimal) << block.log.front();
  // The network binds: the block level's plan (both houses) is worth more than any that fits.
  ASSERT_GT(block.outcome.objective, 1.1 * full.outcome.objective);

  // Whatever the network costs against the block level, the plan is the pickups MILP's.
  f.in.options.accept_gap = 1.0;
  const auto two = planStep(f.in);
  ASSERT_TRUE(two.outcome.hasSolution()) << two.log.front();
  EXPECT_TRUE(logMentions(two, "choosing the pickups on the network")) << two.log.front();
  EXPECT_TRUE(logMentions(two, "network pickups")) << two.log.front();
  EXPECT_FALSE(logMentions(two, "solving the full model")) << two.log.front();
  EXPECT_LE(two.outcome.max_violation, 1e-5);
  EXPECT_NEAR(two.outcome.objective, full.outcome.objective, 1e-4 * full.outcome.objective);
  EXPECT_GE(two.outcome.best_bound, full.outcome.objective - 1e-6);
  // The near house is served; the far one, whose pickup would need shedding, is not.
  int near_on = 0, far_on = 0;
  for (const auto& h : two.plan.houses)
    for (int k = 0; k < f.n(); ++k) (h.id == "near" ? near_on : far_on) += h.picked_up[k] ? 1 : 0;
  EXPECT_GT(near_on, 0);
  EXPECT_EQ(far_on, 0);
}

}  // namespace
}  // namespace gei::milp
