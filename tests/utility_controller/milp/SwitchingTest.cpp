// ESW_1/ESW_2, SSW_0..SSW_F, Bus_Block_1..5 and the TG constraints on small feeders.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/utility_controller/milp/SmallFeeder.h"
#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/BlackStartPlanner.h"

namespace gei::milp {
namespace {

using test::SmallFeeder;

// Two live islands: A (small BESS1, hungry GEI houses) and B (big BESS2, no
// load), joined by one switch of the given kind. Closing it would let BESS2
// serve A's houses, so the solver wants to close it.
SmallFeeder twoIslands(SwitchKind kind) {
  SmallFeeder f(6);
  const int a = f.block("A", true, 0);
  const int b = f.block("B", true, 1);
  const int ga = f.bus("ga", a, true);
  const int a1 = f.bus("a1", a);
  const int gb = f.bus("gb", b, true);
  const int b1 = f.bus("b1", b);
  f.line(ga, a1);
  f.line(gb, b1);
  f.sw("S", kind, a1, b1);
  auto& g1 = f.gfm("BESS1", ga, 9.0);
  g1.p_now_kw = 3.0;
  auto& g2 = f.gfm("BESS2", gb, 60.0);
  g2.p_now_kw = 0.0;
  f.geiHouse("h1", a1, 3.0, 12.0);
  f.geiHouse("h2", a1, 0.0, 12.0);
  return f;
}

// Options::sync_before_pickup_first: the two islands synchronize, and an ESW from B
// would pick up a dead block C with a house, in interval 1; with the option they take
// turns (and without it the MILP does both at once).
TEST(milp_ssw, ASynchronizingIntervalPicksUpNothingWhenAsked) {
  auto f = twoIslands(SwitchKind::Ssw);
  const int c = f.block("C");
  const int c1 = f.bus("c1", c);
  int b1 = -1;
  for (std::size_t i = 0; i < f.in.network.buses.size(); ++i)
    if (f.in.network.buses[i].name == "b1") b1 = static_cast<int>(i);
  ASSERT_GE(b1, 0);
  const int e = f.sw("E", SwitchKind::Esw, b1, c1);
  f.geiHouse("hc", c1, 2.0, 4.0);
  auto both = [&](const BlackStartPlan& p) { return p.switch_closed[0][0] && p.switch_closed[static_cast<std::size_t>(e)][0]; };
  const auto free = planStep(f.in);
  ASSERT_EQ(free.outcome.status, SolveStatus::Optimal) << free.log.front();
  EXPECT_TRUE(both(free.plan)) << "the MILP did not want both at once: the case tests nothing";
  f.in.options.sync_before_pickup_first = true;
  const auto asked = planStep(f.in);
  ASSERT_EQ(asked.outcome.status, SolveStatus::Optimal) << asked.log.front();
  EXPECT_FALSE(both(asked.plan));
  EXPECT_TRUE(asked.plan.switch_closed[0][1] && asked.plan.switch_closed[static_cast<std::size_t>(e)][1])
      << "both by interval 2";
  // Options::no_sync_first: the islands stay apart in interval 1 and merge after.
  f.in.options.sync_before_pickup_first = false;
  f.in.options.no_sync_first = true;
  const auto apart = planStep(f.in);
  ASSERT_EQ(apart.outcome.status, SolveStatus::Optimal) << apart.log.front();
  EXPECT_FALSE(apart.plan.switch_closed[0][0]);
  EXPECT_TRUE(apart.plan.switch_closed[0][1]);
}

TEST(milp_esw, NeverClosesBetweenTwoEnergizedBlocks) {
  const auto r = planStep(twoIslands(SwitchKind::Esw).in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal) << r.log.front();
  for (int k = 0; k < 6; ++k) EXPECT_FALSE(r.plan.switch_closed[0][k]) << "interval " << k + 1;
}

TEST(milp_ssw, ClosesOnlyWithMatchedFrequencyAndZeroFlow) {
  const auto f = twoIslands(SwitchKind::Ssw);
  const auto model = buildBlackStartModel(f.in);
  const auto o = solveWithCbc(model.milp, solveOptionsFrom(f.in.options));
  ASSERT_EQ(o.status, SolveStatus::Optimal) << describe(o);
  const auto plan = extractPlan(f.in, model, o);
  // The same incentive as the ESW case: here the SSW does close.
  int closing = -1;
  for (int k = 0; k < 6 && closing < 0; ++k)
    if (plan.switch_closed[0][k]) closing = k;
  ASSERT_GE(closing, 0) << "the SSW never closed";
  const double eps_f = f.in.options.eps_f_hz, eps_p = f.in.options.eps_flow_kw;
  const auto& ix = model.index;
  for (int k = closing; k < 6; ++k) {
    EXPECT_TRUE(plan.switch_closed[0][k]);  // never reopens
    EXPECT_LE(std::abs(plan.gfms[0].f_hz[k] - plan.gfms[1].f_hz[k]), eps_f + 1e-7) << "k " << k + 1;
  }
  // At the closing instant the flow through the switch line is (near) zero.
  const int sw_line = 2;
  ASSERT_EQ(f.in.network.lines[sw_line].switch_index, 0);
  for (int p = 0; p < 3; ++p) {
    EXPECT_LE(std::abs(o.x[ix.line_p_kw[sw_line][p][closing]]), eps_p + 1e-7);
    EXPECT_LE(std::abs(o.x[ix.line_q_kvar[sw_line][p][closing]]), eps_p + 1e-7);
  }
  // Afterwards BESS2 does carry A's load through it.
  double later = 0.0;
  for (int k = closing + 1; k < 6; ++k)
    for (int p = 0; p < 3; ++p) later += std::abs(o.x[ix.line_p_kw[sw_line][p][k]]);
  EXPECT_GT(later, 1.0);
  // Without the shift the droop frequencies differ: the matching used it.
  bool shifted = false;
  for (const auto& g : plan.gfms)
    for (int k = closing; k < 6; ++k) shifted = shifted || std::abs(g.shift_hz[k]) > 1e-4;
  EXPECT_TRUE(shifted);
}

TEST(milp_ssw, StaysOpenWhenFrequenciesCannotMatch) {
  auto f = twoIslands(SwitchKind::Ssw);
  for (auto& g : f.in.gfms) g.syn_min_hz = g.syn_max_hz = 0.0;  // no shift allowed
  // BESS1 carries at least h1's 3 kW on 9 kVA: f1 <= 60 (1 - (3/9)/20) = 59 Hz.
  // BESS2's island has no load, so f2 = 60 Hz until the switch closes: the
  // frequencies never agree within eps, and the SSW never closes.
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  for (int k = 0; k < 6; ++k) {
    EXPECT_FALSE(r.plan.switch_closed[0][k]) << "k " << k + 1;
    EXPECT_LE(r.plan.gfms[0].f_hz[k], 59.0 + 1e-6);
  }
}

// G --S1-- B1 --S2-- B2, everything dead: one block per interval along the path.
TEST(milp_bus_block, EnergizesOneHopPerInterval) {
  SmallFeeder f(5);
  const int g = f.block("G"), b1 = f.block("B1"), b2 = f.block("B2");
  const int ng = f.bus("g", g, true), n1 = f.bus("1", b1), n2 = f.bus("2", b1), n3 = f.bus("3", b2);
  f.line(n1, n2);
  f.sw("S1", SwitchKind::Esw, ng, n1);
  f.sw("S2", SwitchKind::Esw, n2, n3);
  f.gfm("BESS1", ng, 60.0);
  f.geiHouse("h1", n2, 0.0, 2.0);
  f.geiHouse("h2", n3, 0.0, 2.0);
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  const auto& p = r.plan;
  EXPECT_TRUE(p.block_energized[0][0]);
  EXPECT_FALSE(p.block_energized[1][0]);
  EXPECT_TRUE(p.block_energized[1][1]);
  EXPECT_FALSE(p.block_energized[2][1]);
  EXPECT_TRUE(p.block_energized[2][2]);
  // Bus_Block_1: a block is live exactly when a switch into it is closed.
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(p.block_energized[1][k], p.switch_closed[0][k]);
    EXPECT_EQ(p.block_energized[2][k], p.switch_closed[1][k]);
  }
}

// A dead block X between two live islands: it is energized from one side only,
// never by both ESWs (that would merge the islands unsynchronized).
TEST(milp_bus_block, DeadBlockNeverMergesTwoIslands) {
  SmallFeeder f(5);
  const int a = f.block("A", true, 0), x = f.block("X"), b = f.block("B", true, 1);
  const int ga = f.bus("ga", a, true), x1 = f.bus("x1", x), x2 = f.bus("x2", x), gb = f.bus("gb", b, true);
  f.line(x1, x2);
  f.sw("Sa", SwitchKind::Esw, ga, x1);
  f.sw("Sb", SwitchKind::Esw, x2, gb);
  f.gfm("BESS1", ga, 12.0);
  f.gfm("BESS2", gb, 12.0);
  f.geiHouse("h1", x1, 0.0, 10.0);  // more than one BESS can give: both would help
  f.geiHouse("h2", x2, 0.0, 10.0);
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  bool energized = false;
  for (int k = 0; k < 5; ++k) {
    EXPECT_FALSE(r.plan.switch_closed[0][k] && r.plan.switch_closed[1][k]) << "k " << k + 1;
    energized = energized || r.plan.block_energized[1][k];
  }
  EXPECT_TRUE(energized);
}

// Bus_Block_2 and the fixed past: a block energized now stays energized even
// when keeping it costs (its house's lower bound cannot be met: shed).
TEST(milp_bus_block, EnergizedBlocksStayEnergized) {
  SmallFeeder f(4);
  const int g = f.block("G", true, 0), b1 = f.block("B1", true, 0);
  const int ng = f.bus("g", g, true), n1 = f.bus("1", b1);
  f.sw("S1", SwitchKind::Esw, ng, n1, true);
  auto& gfm = f.gfm("BESS1", ng, 30.0, 1.0);
  gfm.e_now_kwh = 1.0;
  gfm.p_now_kw = 8.0;
  f.geiHouse("h1", n1, 8.0, 8.0);
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal) << r.log.front();
  double shed = 0.0;
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(r.plan.block_energized[0][k]);
    EXPECT_TRUE(r.plan.block_energized[1][k]);
    EXPECT_TRUE(r.plan.switch_closed[0][k]);
    shed += r.plan.houses[0].shed_kw[k];
  }
  EXPECT_GT(shed, 1.0);  // 32 kW x 15 min wanted, 1 kWh available
  EXPECT_GE(r.plan.gfms[0].e_kwh.back(), -1e-6);
}

// The feeder joins the TG only through its SSW, only once the TG is available
// (interval 3) and at 60 Hz.
TEST(milp_tg, JoinsOnlyWhenAvailableAndAt60Hz) {
  SmallFeeder f(6);
  const int g = f.block("G", true, 0), t = f.block("TG");
  const int ng = f.bus("g", g, true), n1 = f.bus("1", g), nt = f.bus("tg", t, false, true);
  f.line(ng, n1);
  f.sw("S14", SwitchKind::Ssw, n1, nt);
  auto& gfm = f.gfm("BESS1", ng, 12.0);
  gfm.p_now_kw = 4.0;
  f.geiHouse("h1", n1, 4.0, 30.0);
  f.tg(nt, 300.0, 3);
  const auto model = buildBlackStartModel(f.in);
  const auto o = solveWithCbc(model.milp, solveOptionsFrom(f.in.options));
  ASSERT_EQ(o.status, SolveStatus::Optimal) << describe(o);
  const auto plan = extractPlan(f.in, model, o);
  bool closed_ever = false;
  for (int k = 0; k < 6; ++k) {
    if (k < 2) {
      EXPECT_FALSE(plan.switch_closed[0][k]) << "closed before the TG is back, k " << k + 1;
    }
    if (plan.switch_closed[0][k]) {
      closed_ever = true;
      EXPECT_NEAR(plan.gfms[0].f_hz[k], 60.0, f.in.options.eps_f_hz + 1e-7);
    }
  }
  EXPECT_TRUE(closed_ever);
  // While joined, the TG carries the house beyond the BESS's rating.
  EXPECT_GT(plan.houses[0].dispatch_kw[5], 12.0);

  // The switching bound holds (not below the optimum) and is no looser than the plain LP.
  const double b = switchingBound(f.in, model).bound;
  EXPECT_GE(b, o.objective - 1e-6);
  EXPECT_LE(b, lpRelaxationBound(model.milp) + 1e-6);
  // Once the switch is closed by the state, it is the plain LP relaxation's bound.
  auto joined = f.in;
  joined.network.switches[0].closed_now = true;
  joined.network.blocks[t].energized_now = true;
  joined.network.blocks[t].island_now = 0;
  joined.tg.available.assign(6, true);
  const auto joined_model = buildBlackStartModel(joined);
  EXPECT_NEAR(switchingBound(joined, joined_model).bound, lpRelaxationBound(joined_model.milp), 1e-6);
}

TEST(milp_ssw, BranchingOnBothSynchronizingSwitchesGivesAValidBound) {
  // Two islands joined by an SSW, and the TG (back from interval 3) behind a second SSW
  // on island B: switchingBound branches on both switches' closing intervals.
  auto f = twoIslands(SwitchKind::Ssw);
  const int t = f.block("TG");
  const int nt = f.bus("tg", t, false, true);
  f.sw("S14", SwitchKind::Ssw, 3, nt);  // bus 3: b1
  f.tg(nt, 300.0, 2);
  ASSERT_TRUE(validate(f.in).empty()) << validate(f.in).front();
  const auto model = buildBlackStartModel(f.in);
  const auto o = solveWithCbc(model.milp, solveOptionsFrom(f.in.options));
  ASSERT_EQ(o.status, SolveStatus::Optimal) << describe(o);
  const auto full = switchingBound(f.in, model);
  ASSERT_TRUE(full.stopped.empty()) << full.stopped;
  const double b = full.bound;
  EXPECT_GE(b, o.objective - 1e-6);
  EXPECT_LE(b, lpRelaxationBound(model.milp) + 1e-6);
  EXPECT_GE(full.lps, 2);  // it did branch
  // Two LPs side by side search the same tree: the same bound.
  SwitchingBoundOptions two_lps;
  two_lps.threads = 2;
  const auto side_by_side = switchingBound(f.in, model, two_lps);
  EXPECT_TRUE(side_by_side.stopped.empty()) << side_by_side.stopped;
  EXPECT_NEAR(side_by_side.bound, b, 1e-6);
  // Out of LPs before the search ends: the largest LP left open (here the root's, the
  // plain LP relaxation), valid and looser, and it says why it stopped.
  SwitchingBoundOptions few;
  few.max_lps = 1;
  const auto cut_short = switchingBound(f.in, model, few);
  EXPECT_EQ(cut_short.stopped, "LP budget spent");
  EXPECT_NEAR(cut_short.bound, lpRelaxationBound(model.milp), 1e-6);
  EXPECT_GT(cut_short.bound, b + 1e-6);
  // Known to be above what the caller has: it gives up; just below, it does not.
  SwitchingBoundOptions give_up;
  give_up.give_up_above = b - 1.0;
  EXPECT_EQ(switchingBound(f.in, model, give_up).bound, kInf);
  give_up.give_up_above = b + 1.0;
  EXPECT_NEAR(switchingBound(f.in, model, give_up).bound, b, 1e-6);
  // A floor at the optimum's objective prunes what cannot beat it and changes no bound
  // above it; a floor above every leaf is the answer (and valid: nothing beats it).
  SwitchingBoundOptions floor;
  floor.floor = o.objective;
  const auto floored = switchingBound(f.in, model, floor);
  EXPECT_NEAR(floored.bound, std::max(b, o.objective), 1e-6);
  EXPECT_LE(floored.lps, full.lps);
  floor.floor = b + 5.0;
  EXPECT_NEAR(switchingBound(f.in, model, floor).bound, b + 5.0, 1e-9);
}

}  // namespace
}  // namespace gei::milp
