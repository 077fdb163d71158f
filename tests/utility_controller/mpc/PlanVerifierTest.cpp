// The plan's first interval simulated before it is sent, and the repair that follows a
// failed check (PlanVerifier.h), on a small hand-checkable feeder.
#include <gtest/gtest.h>

#include <cmath>

#include "common/dynamics/VsgResponse.h"
#include "tests/utility_controller/milp/SmallFeeder.h"
#include "utility_controller/mpc/PlanVerifier.h"

namespace gei::mpc {
namespace {

using milp::test::SmallFeeder;

// G (live, 30 kVA; the default scenario's VSG: H 5 s, D 20, k_f 100, T_g 0.5 s) with a GEI
// house of range [0, 25] kW in its own block: the MILP picks up as much as its nadir row
// allows at once.
SmallFeeder liveFeeder(double milp_nadir_hz) {
  SmallFeeder f(4);
  const int g = f.block("G", true, 0);
  const int ng = f.bus("g", g, true);
  auto& G = f.gfm("BESS1", ng, 30.0);
  G.damping_pu = 20.0;
  G.droop_pu = 100.0;
  G.governor_tau_s = 0.5;
  G.nadir_max_dev_hz = milp_nadir_hz;
  f.geiHouse("h1", ng, 0.0, 25.0);
  return f;
}

double firstStepKw(const milp::BlackStartPlan& p) {
  double kw = 0;
  for (const auto& ph : p.gfms[0].p_kw)
    if (!ph.empty()) kw += ph[0];
  return kw;
}

VerifyLimits wide() {
  VerifyLimits l;
  l.frequency_min_hz = 55.0;
  l.frequency_max_hz = 65.0;
  l.qss_max_deviation_hz = 3.0;
  l.rocof_hz_per_s = 10.0;
  l.nadir_max_deviation_hz = 0.2;
  return l;
}

TEST(mpc_verifier, SimulatedNadirMatchesTheClosedForm) {
  auto f = liveFeeder(0.2);
  const auto r = milp::planStep(f.in);
  ASSERT_EQ(r.plan.source, milp::PlanSource::Milp);
  const double step = firstStepKw(r.plan);
  EXPECT_GT(step, 5.0);
  const auto v = verifyFirstInterval(f.in, r.plan, wide());
  ASSERT_EQ(v.gfms.size(), 1u);
  EXPECT_NEAR(v.gfms[0].step_kw, step, 1e-9);  // from 0 kW now
  const dynamics::VsgResponse a({30.0, 5.0, 20.0, 100.0, 0.5}, step, v.gfms[0].shift_step_hz);
  EXPECT_NEAR(v.gfms[0].f_min_hz - v.gfms[0].f_start_hz, a.lowestHz(), 1e-3 * std::abs(a.lowestHz()));
  // The MILP planned its nadir within its row (0.2 Hz); the simulation agrees.
  EXPECT_LE(v.gfms[0].f_start_hz - v.gfms[0].f_min_hz, 0.2 * (1 + 1e-3));
}

TEST(mpc_verifier, AFailingFirstIntervalIsRepairedAndTheRepairHolds) {
  // The MILP may dip 0.2 Hz; the check allows 0.1 Hz: the first plan fails it.
  auto f = liveFeeder(0.2);
  auto lim = wide();
  lim.nadir_max_deviation_hz = 0.1;
  const auto first = milp::planStep(f.in);
  ASSERT_FALSE(verifyFirstInterval(f.in, first.plan, lim).ok);
  int warnings = 0;
  const auto step = planVerified(f.in, nullptr, lim, {}, [&](bool warn, const std::string&) { warnings += warn; });
  EXPECT_GE(step.repairs, 1);
  EXPECT_GE(warnings, step.repairs);
  ASSERT_EQ(step.result.plan.source, milp::PlanSource::Milp);
  EXPECT_TRUE(step.verdict.ok) << step.verdict.describe();
  const auto again = verifyFirstInterval(f.in, step.result.plan, lim);
  EXPECT_TRUE(again.ok);
  EXPECT_LE(again.gfms[0].f_start_hz - again.gfms[0].f_min_hz, 0.1 * (1 - lim.tolerance) + 1e-9);
  // Smaller than the failed one, and not needlessly small.
  EXPECT_LT(firstStepKw(step.result.plan), firstStepKw(first.plan));
  EXPECT_GT(firstStepKw(step.result.plan), 0.5 * firstStepKw(first.plan) * 0.98 * 0.9);
}

TEST(mpc_verifier, NoRepairLeftSendsTheFallback) {
  auto f = liveFeeder(0.2);
  auto lim = wide();
  lim.nadir_max_deviation_hz = 0.1;
  RepairOptions o;
  o.max_repairs = 0;
  const auto step = planVerified(f.in, nullptr, lim, o, [](bool, const std::string&) {});
  EXPECT_EQ(step.repairs, 0);
  EXPECT_EQ(step.result.plan.source, milp::PlanSource::Fallback);
}

// The MILP's response rows hold for every step within the GFM's stated mismatch: the first
// step, bound by its nadir row, comes in smaller by exactly that mismatch (the rows are
// linear in the step), and its far end still keeps the nadir row in simulation.
TEST(mpc_verifier, AStatedMismatchNarrowsThePlannedStepByItself) {
  auto f = liveFeeder(0.2);
  const double free_step = firstStepKw(milp::planStep(f.in).plan);
  f.in.gfms[0].step_mismatch_kw = 1.5;
  const auto r = milp::planStep(f.in);
  ASSERT_EQ(r.plan.source, milp::PlanSource::Milp);
  EXPECT_NEAR(firstStepKw(r.plan), free_step - 1.5, 0.02 * free_step);
  auto lim = wide();
  lim.nadir_max_deviation_hz = 0.2;
  lim.tolerance = 0.0;
  lim.mismatch.base_kw = 1.5;
  const auto v = verifyFirstInterval(f.in, r.plan, lim);
  EXPECT_TRUE(v.ok) << v.describe();
  // The plan made without it fails the check that simulates the step 1.5 kW larger.
  f.in.gfms[0].step_mismatch_kw = 0.0;
  EXPECT_FALSE(verifyFirstInterval(f.in, milp::planStep(f.in).plan, lim).ok);
}

// The houses' errors add to the stated mismatch as 3 sigma of their sum: passive houses'
// forecast errors and GEI houses' residuals, independent.
TEST(mpc_verifier, StatedMismatchOfTheServedHouses) {
  MismatchSpec m{0.5, 0.05, 0.0, 3.0};
  EXPECT_DOUBLE_EQ(statedMismatchKw(m, {}), 0.5);
  // Four 5 kW houses: sigma = 0.05 / sqrt(3) * 10 kW.
  EXPECT_NEAR(statedMismatchKw(m, {4 * 25.0, 0}), 0.5 + 3.0 * 0.05 / std::sqrt(3.0) * 10.0, 1e-12);
  // 100 GEI houses of 0.05 kW each: sigma 0.5 kW; with the passive ones, in quadrature.
  m.gei_residual_kw = 0.05;
  EXPECT_NEAR(statedMismatchKw(m, {0.0, 100}), 0.5 + 3.0 * 0.5, 1e-12);
  const double passive_sigma = 0.05 / std::sqrt(3.0) * 10.0;
  EXPECT_NEAR(statedMismatchKw(m, {4 * 25.0, 100}), 0.5 + 3.0 * std::hypot(passive_sigma, 0.5), 1e-12);
  EXPECT_DOUBLE_EQ(statedMismatchKw(m, {0.0, -3}), 0.5);  // nothing below zero houses
}

TEST(mpc_verifier, AMergeIsSimulatedAsOneIsland) {
  // Two live GFMs in islands 0 and 1 at different frequencies; the plan closes the SSW
  // between them: one island, one nadir, both GFMs share it.
  SmallFeeder f(3);
  const int a = f.block("A", true, 0), b = f.block("B", true, 1);
  const int na = f.bus("a", a, true), nb = f.bus("b", b, true);
  f.sw("S7", milp::SwitchKind::Ssw, na, nb);
  for (int g = 0; g < 2; ++g) {
    auto& G = f.gfm(g == 0 ? "BESS1" : "BESS2", g == 0 ? na : nb, 30.0);
    G.damping_pu = 20.0, G.droop_pu = 100.0, G.governor_tau_s = 0.5;
    G.f_now_hz = g == 0 ? 59.9 : 59.8;
  }
  milp::BlackStartPlan p;
  p.n = 3;
  p.switch_closed = {{true, true, true}};
  p.block_energized = {{true, true, true}, {true, true, true}};
  p.gfms.resize(2);
  for (auto& g : p.gfms) {
    g.p_kw[0] = {1.0, 1.0, 1.0};
    g.shift_hz = {0.0, 0.0, 0.0};
  }
  const auto v = verifyFirstInterval(f.in, p, wide());
  ASSERT_EQ(v.gfms.size(), 2u);
  EXPECT_EQ(v.gfms[0].island, v.gfms[1].island);
  EXPECT_NEAR(v.gfms[0].f_start_hz, 59.85, 1e-9);  // equal inertias: the mean
  EXPECT_DOUBLE_EQ(v.gfms[0].f_end_hz, v.gfms[1].f_end_hz);
  // Until the synchronizer closes, BESS2's island stays at its 59.8 Hz.
  EXPECT_NEAR(v.gfms[1].f_min_hz, 59.8, 1e-6);
  EXPECT_LT(v.gfms[0].f_min_hz, 59.85);
}

// Two live islands synchronize while an ESW energizes a block from one of them: until the
// close, that island alone carries the block's load. Merged, the 8 kW step on 60 kVA is a
// RoCoF of 60 x 8 / (2 x 5 x 60) = 0.8 Hz/s; on BESS2 alone, 1.6 Hz/s.
TEST(mpc_verifier, AnIslandIsCheckedAloneUntilItsSynchronizingClose) {
  SmallFeeder f(3);
  const int a = f.block("A", true, 0), b = f.block("B", true, 1), c = f.block("C");
  const int na = f.bus("a", a, true), nb = f.bus("b", b, true), nc = f.bus("c", c);
  f.sw("S7", milp::SwitchKind::Ssw, na, nb);
  f.sw("S3", milp::SwitchKind::Esw, nb, nc);
  for (int g = 0; g < 2; ++g) {
    auto& G = f.gfm(g == 0 ? "BESS1" : "BESS2", g == 0 ? na : nb, 30.0);
    G.damping_pu = 20.0, G.droop_pu = 100.0, G.governor_tau_s = 0.5;
  }
  f.passiveHouse("h1", nc, 8.0);
  milp::BlackStartPlan p;
  p.n = 3;
  p.switch_closed = {{true, true, true}, {true, true, true}};
  p.block_energized = {{true, true, true}, {true, true, true}, {true, true, true}};
  p.gfms.resize(2);
  for (auto& g : p.gfms) {
    g.p_kw[0] = {4.0 / 3, 4.0 / 3, 4.0 / 3};
    g.shift_hz = {0.0, 0.0, 0.0};
  }
  p.houses.resize(1);
  p.houses[0].dispatch_kw = {8.0, 8.0, 8.0};
  p.houses[0].picked_up = {true, true, true};
  auto lim = wide();
  lim.tolerance = 0.0;
  lim.nadir_max_deviation_hz = 0.5;
  lim.rocof_hz_per_s = 1.2;
  const auto v = verifyFirstInterval(f.in, p, lim);
  ASSERT_EQ(v.gfms.size(), 2u);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.gfms[1].worst, "RoCoF before the merge") << v.describe();
  EXPECT_NEAR(std::abs(v.gfms[1].rocof_hz_s), 1.6, 0.02);
  EXPECT_NEAR(v.gfms[1].step_before_merge_kw, 8.0, 1e-9);
  EXPECT_NEAR(v.gfms[0].step_before_merge_kw, 0.0, 1e-9);
  EXPECT_NE(v.describe().find("its island's step before the merge 8 kW"), std::string::npos) << v.describe();
  EXPECT_LE(v.gfms[0].ratio, 1.0) << v.describe();  // BESS1's island alone has no step
  // With room for the island alone (2 Hz/s), it passes.
  lim.rocof_hz_per_s = 2.0;
  EXPECT_TRUE(verifyFirstInterval(f.in, p, lim).ok) << verifyFirstInterval(f.in, p, lim).describe();
}

// Two live islands, A (BESS1, 60 kVA) and B (BESS2, 9 kVA), joined by the SSW S; a dead
// block C that the ESW E energizes from B's side. Switch indices: S 0, E 1.
SmallFeeder twoIslandsAndADeadBlock() {
  SmallFeeder f(6);
  const int a = f.block("A", true, 0), b = f.block("B", true, 1), c = f.block("C");
  const int ga = f.bus("ga", a, true), gb = f.bus("gb", b, true), a1 = f.bus("a1", a), b1 = f.bus("b1", b);
  const int c1 = f.bus("c1", c);
  f.line(ga, a1);
  f.line(gb, b1);
  f.sw("S", milp::SwitchKind::Ssw, a1, b1);
  f.sw("E", milp::SwitchKind::Esw, b1, c1);
  for (int g = 0; g < 2; ++g) {
    auto& G = f.gfm(g == 0 ? "BESS1" : "BESS2", g == 0 ? ga : gb, g == 0 ? 60.0 : 9.0);
    G.damping_pu = 20.0, G.droop_pu = 100.0, G.governor_tau_s = 0.5;
    G.rocof_max_hz_per_s = 2.0;
  }
  return f;
}

// The repair for an island that fails alone before its synchronizing close: the MILP
// merges A and B and picks C up from B's side in interval 1; B alone (9 kVA) cannot take
// C's load before the close. The repaired plan does not pick up C from B while they
// synchronize, and passes.
TEST(mpc_verifier, AnIslandFailingAloneIsRepairedBySynchronizingFirst) {
  auto f = twoIslandsAndADeadBlock();
  const int a1 = 2, c1 = 4, e = 1;
  f.geiHouse("ha", a1, 0.0, 12.0);
  f.geiHouse("hc", c1, 3.0, 6.0);
  auto lim = wide();
  lim.rocof_hz_per_s = 2.0;
  lim.nadir_max_deviation_hz = 0.5;
  const auto first = milp::planStep(f.in);
  ASSERT_EQ(first.plan.source, milp::PlanSource::Milp);
  const auto v = verifyFirstInterval(f.in, first.plan, lim);
  const bool both = first.plan.switch_closed[0][0] && first.plan.switch_closed[static_cast<std::size_t>(e)][0];
  ASSERT_TRUE(both && !v.ok && v.gfms[1].worst.find("before the merge") != std::string::npos)
      << "the case does not test the repair: " << v.describe();
  const auto step = planVerified(f.in, nullptr, lim, {}, [](bool, const std::string&) {});
  ASSERT_EQ(step.result.plan.source, milp::PlanSource::Milp) << step.verdict.describe();
  EXPECT_TRUE(step.verdict.ok) << step.verdict.describe();
  EXPECT_FALSE(step.result.plan.switch_closed[0][0] && step.result.plan.switch_closed[static_cast<std::size_t>(e)][0]);
}

// An island loaded to 80 % sits 0.4 Hz low: its stated mismatch alone (5.5 kW, 0.09 Hz of
// QSS plus its transient) takes it out of the band even with no step at all, which no
// narrowing of the step can repair. The repair makes the band rows hold for the whole
// mismatch: the plan raises the frequency by a shift, and passes.
TEST(mpc_verifier, AnIslandTheMismatchTakesOutOfTheBandIsShiftedUp) {
  SmallFeeder f(4);
  const int g = f.block("G", true, 0);
  const int ng = f.bus("g", g, true);
  auto& G = f.gfm("BESS1", ng, 30.0);
  G.damping_pu = 20.0, G.droop_pu = 100.0, G.governor_tau_s = 0.5;
  G.rocof_max_hz_per_s = 2.0, G.nadir_max_dev_hz = 0.5, G.qss_max_dev_hz = 0.5;
  G.syn_min_hz = -0.5, G.syn_max_hz = 0.5;
  G.p_now_kw = 24.0;
  G.f_now_hz = 60.0 - 60.0 * 24.0 / (30.0 * 120.0);  // its QSS at 24 kW, no shift
  G.f_min_hz = 59.52, G.f_max_hz = 60.48;            // the MPC's band, tightened as MpcPolicy does
  G.step_mismatch_kw = 5.5;
  f.geiHouse("h1", ng, 24.0, 24.0);
  VerifyLimits lim;  // the scenario's limits: 59.5-60.5 Hz, QSS and nadir 0.5 Hz, RoCoF 2 Hz/s
  lim.mismatch.base_kw = 5.5;
  const auto first = milp::planStep(f.in);
  ASSERT_EQ(first.plan.source, milp::PlanSource::Milp);
  const auto v = verifyFirstInterval(f.in, first.plan, lim);
  ASSERT_TRUE(!v.ok && v.gfms[0].worst == "band (low)" && std::abs(v.gfms[0].step_kw) < 0.1)
      << "the case does not test the repair: " << v.describe();
  const auto step = planVerified(f.in, nullptr, lim, {}, [](bool, const std::string&) {});
  ASSERT_EQ(step.result.plan.source, milp::PlanSource::Milp) << step.verdict.describe();
  EXPECT_TRUE(step.verdict.ok) << step.verdict.describe();
  EXPECT_GT(step.verdict.gfms[0].shift_step_hz, 0.0);  // raised, not narrowed
  EXPECT_GE(step.verdict.gfms[0].f_min_hz, 59.5);
}

// An island loaded to 80 % that the plan synchronizes in interval 1, with no pickup on its
// side: alone until the close, its stated mismatch (1.5 kW on 9 kVA) takes it out of the
// band at zero step. Forbidding pickups while it synchronizes cannot help, so the repairs
// are: synchronize later, then (the island now fails as itself) shift it up.
TEST(mpc_verifier, AnIslandTheMismatchTakesOutOfTheBandAloneSynchronizesLater) {
  auto f = twoIslandsAndADeadBlock();
  const int a1 = 2, b1 = 3;
  for (int g = 0; g < 2; ++g) {
    const double kva = g == 0 ? 60.0 : 9.0, load = g == 0 ? 6.0 : 7.2;
    auto& G = f.in.gfms[static_cast<std::size_t>(g)];
    G.nadir_max_dev_hz = 0.5, G.qss_max_dev_hz = 0.5;
    G.syn_min_hz = -0.5, G.syn_max_hz = 0.5;
    G.p_now_kw = load;
    G.f_now_hz = 60.0 - 60.0 * load / (kva * 120.0);  // BESS2 at 59.6 Hz
    G.f_min_hz = 59.52, G.f_max_hz = 60.48;
    G.step_mismatch_kw = 1.5;  // each island its own
  }
  f.geiHouse("ha", a1, 6.0, 6.0);
  f.geiHouse("hb", b1, 7.2, 7.2);
  VerifyLimits lim;
  lim.mismatch.base_kw = 1.5;
  const auto first = milp::planStep(f.in);
  ASSERT_EQ(first.plan.source, milp::PlanSource::Milp);
  const auto v = verifyFirstInterval(f.in, first.plan, lim);
  ASSERT_TRUE(first.plan.switch_closed[0][0] && !v.ok && v.gfms[1].worst == "band (low) before the merge" &&
              std::abs(v.gfms[1].step_before_merge_kw) < 0.1)
      << "the case does not test the repair: " << v.describe();
  EXPECT_NEAR(v.gfms[1].mismatch_before_merge_kw, 1.5, 1e-9);
  const auto step = planVerified(f.in, nullptr, lim, {}, [](bool, const std::string&) {});
  ASSERT_EQ(step.result.plan.source, milp::PlanSource::Milp) << step.verdict.describe();
  EXPECT_TRUE(step.verdict.ok) << step.verdict.describe();
  EXPECT_EQ(step.repairs, 2);
  EXPECT_FALSE(step.result.plan.switch_closed[0][0]);
  EXPECT_GT(step.verdict.gfms[1].shift_step_hz, 0.0);
}

}  // namespace
}  // namespace gei::mpc
