// GEI dispatch ranges, passive-house pickup, GFL PVs, the shed slack, the
// fallback plan and the MIP start from a shifted plan.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/utility_controller/milp/SmallFeeder.h"
#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/BlackStartPlanner.h"
#include "utility_controller/milp/StartHeuristics.h"

namespace gei::milp {
namespace {

using test::SmallFeeder;

// G (live) --S1-- B1 --S2-- B2; houses and a PV in B1 and B2.
SmallFeeder loadFeeder() {
  SmallFeeder f(6);
  const int g = f.block("G", true, 0), b1 = f.block("B1"), b2 = f.block("B2");
  const int ng = f.bus("g", g, true), n1 = f.bus("1", b1), n2 = f.bus("2", b1), n3 = f.bus("3", b2);
  f.line(n1, n2);
  f.sw("S1", SwitchKind::Esw, ng, n1);
  f.sw("S2", SwitchKind::Esw, n2, n3);
  auto& gfm = f.gfm("BESS1", ng, 30.0, 50.0);
  gfm.rocof_max_hz_per_s = 1.0;  // 5 kW steps at most
  return f;
}

// loadFeeder with S1 closed and B1 energized in G's island.
SmallFeeder loadFeederWithB1Live() {
  auto f = loadFeeder();
  f.in.network.blocks[1].energized_now = true;
  f.in.network.blocks[1].island_now = 0;
  f.in.network.switches[0].closed_now = true;
  return f;
}

TEST(milp_gei, DispatchNeverLeavesItsRange) {
  auto f = loadFeeder();
  // Varying, single-phase and negative (exporting) ranges.
  auto& h1 = f.geiHouse("h1", 1, 0.5, 3.0, {true, false, false});
  h1.lower_kw = {0.5, 1.0, 1.5, 0.0, -1.0, 0.2};
  h1.upper_kw = {3.0, 3.5, 2.0, 1.0, 0.5, 4.0};
  f.geiHouse("h2", 2, 1.0, 2.5, {false, true, false});
  f.geiHouse("h3", 3, -2.0, -0.5);
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal) << r.log.front();
  for (std::size_t h = 0; h < 3; ++h) {
    const auto& H = f.in.houses[h];
    const int blk = f.in.network.buses[H.bus].block;
    for (int k = 0; k < 6; ++k) {
      const double p = r.plan.houses[h].dispatch_kw[k];
      EXPECT_NEAR(r.plan.houses[h].shed_kw[k], 0.0, 1e-7);
      if (r.plan.block_energized[blk][k]) {
        EXPECT_GE(p, H.lower_kw[k] - 1e-7) << H.id << " k " << k + 1;
        EXPECT_LE(p, H.upper_kw[k] + 1e-7) << H.id << " k " << k + 1;
      } else {
        EXPECT_NEAR(p, 0.0, 1e-7) << H.id << " k " << k + 1;
      }
    }
  }
  EXPECT_TRUE(r.plan.block_energized[1][5]);
}

TEST(milp_pickup, PassiveHousesOnlyInEnergizedBlocksAndStayUp) {
  auto f = loadFeeder();
  for (int i = 0; i < 3; ++i) f.passiveHouse("p" + std::to_string(i), 1 + i % 2, 4.0);
  f.passiveHouse("p3", 3, 4.0);
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  int total = 0;
  for (std::size_t h = 0; h < f.in.houses.size(); ++h) {
    const int blk = f.in.network.buses[f.in.houses[h].bus].block;
    for (int k = 0; k < 6; ++k) {
      const bool up = r.plan.houses[h].picked_up[k];
      if (up) {
        EXPECT_TRUE(r.plan.block_energized[blk][k]);
      }
      if (k > 0 && r.plan.houses[h].picked_up[k - 1]) {
        EXPECT_TRUE(up);
      }
      EXPECT_NEAR(r.plan.houses[h].dispatch_kw[k], up ? 4.0 : 0.0, 1e-6);
    }
    total += r.plan.houses[h].picked_up[5] ? 1 : 0;
  }
  EXPECT_EQ(total, 4);
  // RoCoF allows 5 kW per step: at most one 4 kW house picked up per interval.
  for (int k = 0; k < 6; ++k) {
    int added = 0;
    for (const auto& h : r.plan.houses) added += (h.picked_up[k] && (k == 0 || !h.picked_up[k - 1])) ? 1 : 0;
    EXPECT_LE(added, 1) << "k " << k + 1;
  }
}

TEST(milp_pv, InjectsOnlyWhenEnergizedUpToForecast) {
  auto f = loadFeeder();
  f.pv("PV1", 3, 6.0).forecast_kw = {6, 6, 6, 2, 0, 6};
  f.geiHouse("h1", 3, 0.0, 20.0);
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  bool used = false;
  for (int k = 0; k < 6; ++k) {
    const double p = r.plan.pv_kw[0][k];
    EXPECT_LE(p, f.in.pvs[0].forecast_kw[k] + 1e-7);
    EXPECT_GE(p, -1e-9);
    if (!r.plan.block_energized[2][k]) {
      EXPECT_NEAR(p, 0.0, 1e-9) << "k " << k + 1;
    }
    used = used || p > 1.0;
  }
  EXPECT_TRUE(used);
}

// A passive house picked up now and an almost empty battery: without the shed
// slack the step would be infeasible; with it the plan sheds what it must.
TEST(milp_shed, KeepsAStepFeasible) {
  SmallFeeder f(4);
  const int g = f.block("G", true, 0);
  const int ng = f.bus("g", g, true), n1 = f.bus("1", g);
  f.line(ng, n1);
  auto& gfm = f.gfm("BESS1", ng, 30.0, 10.0);
  gfm.e_now_kwh = 0.5;
  gfm.p_now_kw = 6.0;
  f.passiveHouse("p1", n1, 6.0).picked_up_now = true;
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal) << r.log.front();
  double shed = 0.0, served = 0.0;
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(r.plan.houses[0].picked_up[k]);
    shed += r.plan.houses[0].shed_kw[k] * 0.25;
    served += r.plan.houses[0].dispatch_kw[k] * 0.25;
  }
  EXPECT_NEAR(served, 0.5, 1e-5);
  EXPECT_NEAR(shed, 6.0 - 0.5, 1e-5);
}

TEST(milp_fallback, KeepsStateAndLowerBounds) {
  auto f = loadFeederWithB1Live();
  f.geiHouse("h1", 1, 1.5, 3.0);
  f.geiHouse("h2", 3, 1.5, 3.0);
  auto& p = f.passiveHouse("p1", 2, 2.0);
  p.picked_up_now = true;
  const auto plan = fallbackPlan(f.in, "time limit without a solution");
  EXPECT_EQ(plan.source, PlanSource::Fallback);
  for (int k = 0; k < 6; ++k) {
    EXPECT_TRUE(plan.switch_closed[0][k]);
    EXPECT_FALSE(plan.switch_closed[1][k]);
    EXPECT_TRUE(plan.block_energized[1][k]);
    EXPECT_FALSE(plan.block_energized[2][k]);
    EXPECT_DOUBLE_EQ(plan.houses[0].dispatch_kw[k], 1.5);
    EXPECT_DOUBLE_EQ(plan.houses[1].dispatch_kw[k], 0.0);
    EXPECT_DOUBLE_EQ(plan.houses[2].dispatch_kw[k], 2.0);
  }
  const auto step = plan.firstStep();
  EXPECT_TRUE(step.switch_closed[0].second);
  EXPECT_EQ(step.houses[0].p_ref_kw.size(), 6u);
}

// A fallback holds each GEI house where the previous plan had it in the interval just
// ended, not where that plan meant to take it (with switching the fallback does not do).
TEST(milp_fallback, HoldsTheDispatchOfTheIntervalJustEnded) {
  auto f = loadFeederWithB1Live();
  f.geiHouse("h1", 1, 0.5, 3.0);
  BlackStartPlan previous;
  previous.n = 6;
  previous.houses.push_back({"h1", true, {1.0, 2.5, 3.0, 3.0, 3.0, 3.0}, {true, true, true, true, true, true}, {}});
  const auto plan = fallbackPlan(f.in, "no plan passed the frequency check", &previous);
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(plan.houses[0].dispatch_kw[k], 1.0) << k;
  // Inside the house's range now.
  previous.houses[0].dispatch_kw[0] = 0.1;
  EXPECT_DOUBLE_EQ(fallbackPlan(f.in, "again", &previous).houses[0].dispatch_kw[0], 0.5);
}

// A fallback holds the PVs at the previous plan's setpoint and moves them to take up the
// island's load change (a house whose range moved under its held dispatch), within what
// the sun gives: the GFM's output stays where it is.
TEST(milp_fallback, PvsHoldTheirSetpointAndTakeUpTheLoadChange) {
  auto f = loadFeederWithB1Live();
  f.geiHouse("h1", 1, 0.5, 3.0);  // upper 3.0: a held 4.0 kW comes down by 1 kW
  f.pv("PV1", 2, 5.0);
  BlackStartPlan previous;
  previous.n = 6;
  previous.houses.push_back({"h1", true, {4.0, 4.0, 4.0, 4.0, 4.0, 4.0}, {true, true, true, true, true, true}, {}});
  previous.pv_names = {"PV1"};
  previous.pv_kw = {{2.5, 5.0, 5.0, 5.0, 5.0, 5.0}};
  const auto plan = fallbackPlan(f.in, "no plan passed the frequency check", &previous);
  for (int k = 0; k < 6; ++k) {
    EXPECT_DOUBLE_EQ(plan.houses[0].dispatch_kw[k], 3.0) << k;
    EXPECT_DOUBLE_EQ(plan.pv_kw[0][k], 1.5) << k;  // 2.5 held, 1 kW less for the house
  }
  // A load rise is taken up only as far as the sun gives.
  previous.houses[0].dispatch_kw[0] = 0.0;  // held at 0.5 (its lower bound): +0.5 kW
  previous.pv_kw[0][0] = 4.8;
  EXPECT_DOUBLE_EQ(fallbackPlan(f.in, "again", &previous).pv_kw[0][0], 5.0);
  // Without a previous plan: the forecast.
  EXPECT_DOUBLE_EQ(fallbackPlan(f.in, "first").pv_kw[0][0], 5.0);
}

// Less PV raises every GFM phase by a third of it: a load fall is taken up only as far as no
// phase's load rises. One single-phase house down by 1 kW: the PV holds. Houses on a, b and c
// down by 1, 1 and 0.5 kW: 1.5 kW less PV (0.5 a phase), no phase up.
TEST(milp_fallback, APvTakesUpALoadFallOnlyAsFarAsNoPhaseRises) {
  auto f = loadFeederWithB1Live();
  f.geiHouse("ha", 1, 0.5, 3.0, {true, false, false});
  f.pv("PV1", 2, 5.0);
  BlackStartPlan previous;
  previous.n = 6;
  previous.houses.push_back({"ha", true, {4.0, 4.0, 4.0, 4.0, 4.0, 4.0}, {true, true, true, true, true, true}, {}});
  previous.pv_names = {"PV1"};
  previous.pv_kw = {{2.5, 5.0, 5.0, 5.0, 5.0, 5.0}};
  auto plan = fallbackPlan(f.in, "one phase", &previous);
  EXPECT_DOUBLE_EQ(plan.houses[0].dispatch_kw[0], 3.0);
  EXPECT_DOUBLE_EQ(plan.pv_kw[0][0], 2.5);
  f.geiHouse("hb", 1, 0.5, 3.0, {false, true, false});
  f.geiHouse("hc", 1, 0.5, 3.0, {false, false, true});
  previous.houses.push_back({"hb", true, {4.0, 4.0, 4.0, 4.0, 4.0, 4.0}, {true, true, true, true, true, true}, {}});
  previous.houses.push_back({"hc", true, {3.5, 3.5, 3.5, 3.5, 3.5, 3.5}, {true, true, true, true, true, true}, {}});
  plan = fallbackPlan(f.in, "three phases", &previous);
  EXPECT_NEAR(plan.pv_kw[0][0], 1.0, 1e-12);
}

TEST(milp_fallback, InfeasibleSolveYieldsFallback) {
  auto f = loadFeederWithB1Live();
  f.geiHouse("h1", 1, 0.0, 3.0);
  // A 15 kW house exporting at least 15 kW into a block that cannot absorb it
  // (the GFM cannot charge that fast): infeasible, no slack covers exports.
  f.geiHouse("exporter", 2, -15.0, -15.0);
  f.in.gfms[0].s_rated_kva = 6.0;
  const auto r = planStep(f.in);
  EXPECT_EQ(r.outcome.status, SolveStatus::Infeasible) << r.log.front();
  EXPECT_EQ(r.plan.source, PlanSource::Fallback);
  EXPECT_GE(r.log.size(), 2u);
}

TEST(milp_warm_start, ShiftedPlanIsAcceptedAndGivesTheSameOptimum) {
  auto f = loadFeeder();
  f.geiHouse("h1", 2, 0.0, 4.0);
  for (int i = 0; i < 3; ++i) f.passiveHouse("p" + std::to_string(i), 3, 3.0);
  const auto first = planStep(f.in);
  ASSERT_EQ(first.outcome.status, SolveStatus::Optimal);
  // Advance the state by the first step and re-plan with the shifted start.
  auto next = f.in;
  for (std::size_t s = 0; s < next.network.switches.size(); ++s)
    next.network.switches[s].closed_now = first.plan.switch_closed[s][0];
  for (std::size_t b = 0; b < next.network.blocks.size(); ++b) {
    next.network.blocks[b].energized_now = first.plan.block_energized[b][0];
    next.network.blocks[b].island_now = first.plan.block_energized[b][0] ? 0 : -1;
  }
  for (std::size_t h = 0; h < next.houses.size(); ++h)
    next.houses[h].picked_up_now = !next.houses[h].has_gei && first.plan.houses[h].picked_up[0];
  double p0 = 0.0;
  for (int q = 0; q < 3; ++q) p0 += first.plan.gfms[0].p_kw[q][0];
  next.gfms[0].p_now_kw = p0;
  next.gfms[0].e_now_kwh = first.plan.gfms[0].e_kwh[0];
  const auto cold = planStep(next);
  const auto warm = planStep(next, &first.plan);
  ASSERT_EQ(cold.outcome.status, SolveStatus::Optimal);
  ASSERT_EQ(warm.outcome.status, SolveStatus::Optimal);
  EXPECT_TRUE(warm.outcome.used_start);
  EXPECT_NEAR(warm.outcome.objective, cold.outcome.objective, 1e-3 * std::abs(cold.outcome.objective));
  // The start itself respects the new fixed past.
  const auto model = buildBlackStartModel(next);
  for (const auto& [col, v] : shiftedStart(next, model, first.plan)) {
    EXPECT_GE(v, model.milp.columns[col].lb - 1e-9) << model.milp.columns[col].name;
    EXPECT_LE(v, model.milp.columns[col].ub + 1e-9) << model.milp.columns[col].name;
  }
}

// The constructive starts are feasible here, never better than the optimum,
// and the greedy one grows the island and picks up houses.
TEST(milp_start, GreedyAndHoldStartsAreFeasible) {
  auto f = loadFeeder();
  f.geiHouse("h1", 2, 0.0, 4.0);
  for (int i = 0; i < 3; ++i) f.passiveHouse("p" + std::to_string(i), 3, 3.0);
  const auto model = buildBlackStartModel(f.in);
  double hold = 0.0, greedy = 0.0;
  ASSERT_TRUE(evaluateStart(model.milp, holdStart(f.in, model), hold));
  ASSERT_TRUE(evaluateStart(model.milp, greedyStart(f.in, model), greedy));
  EXPECT_NEAR(hold, 0.0, 1e-6);  // nothing energized beyond G, no load there
  EXPECT_GT(greedy, hold + 1.0);
  const auto o = solveWithCbc(model.milp, solveOptionsFrom(f.in.options));
  ASSERT_EQ(o.status, SolveStatus::Optimal);
  EXPECT_LE(greedy, o.objective + 1e-6);
  int picked = 0;
  for (const auto& [col, v] : greedyStart(f.in, model))
    picked += model.milp.columns[col].name.rfind("x_house", 0) == 0 && v > 0.5 ? 1 : 0;
  EXPECT_GT(picked, 0);
}

}  // namespace
}  // namespace gei::milp
