// RoCoF_frequency / nad_frequency and their bounds, Drop_frequency /
// synchronization, battery ch_dis, Drop_voltage and the LinDist3Flow rows.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/utility_controller/milp/SmallFeeder.h"
#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/BlackStartPlanner.h"

namespace gei::milp {
namespace {

using test::SmallFeeder;

// G (live, 30 kVA, H = 5 s) --S1-- B1 with two GEI houses of range [lo, hi] each.
// RoCoF per kW of step: 60 / (2 * 5 * 30) = 0.2 Hz/s; nadir per kW:
// 60 * (1 + 0.5) / (30 * 20) = 0.15 Hz.
SmallFeeder stepFeeder(double lo, double hi) {
  SmallFeeder f(6);
  const int g = f.block("G", true, 0), b1 = f.block("B1");
  const int ng = f.bus("g", g, true), n1 = f.bus("1", b1);
  f.sw("S1", SwitchKind::Esw, ng, n1);
  f.gfm("BESS1", ng, 30.0);
  f.geiHouse("h1", n1, lo, hi);
  f.geiHouse("h2", n1, lo, hi);
  return f;
}

bool everEnergized(const BlackStartPlan& p, int block) {
  for (bool b : p.block_energized[block]) if (b) return true;
  return false;
}

TEST(milp_rocof, BlockTooBigWaitsForLargerSourceOrSmallerStep) {
  // 8 kW fixed step = 1.6 Hz/s > 1 Hz/s: the block cannot be energized.
  auto big = stepFeeder(4.0, 4.0);
  big.in.gfms[0].rocof_max_hz_per_s = 1.0;
  auto r = planStep(big.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  EXPECT_FALSE(everEnergized(r.plan, 1));
  // The ranges allow a smaller step: energized, and each step within 5 kW.
  auto flexible = stepFeeder(0.0, 4.0);
  flexible.in.gfms[0].rocof_max_hz_per_s = 1.0;
  r = planStep(flexible.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  EXPECT_TRUE(everEnergized(r.plan, 1));
  double prev = 0.0;
  for (int k = 0; k < 6; ++k) {
    double p = 0.0;
    for (int q = 0; q < 3; ++q) p += r.plan.gfms[0].p_kw[q][k];
    EXPECT_LE(std::abs(p - prev), 5.0 + 1e-5) << "k " << k + 1;
    // The row holds within the solver's feasibility tolerance (1e-6).
    EXPECT_NEAR(r.plan.gfms[0].rocof_hz_per_s[k], 0.2 * (p - prev), 1e-6 + 1e-9);
    EXPECT_LE(std::abs(r.plan.gfms[0].rocof_hz_per_s[k]), 1.0 + 1e-7);
    prev = p;
  }
  // A larger source (twice the inertia): the fixed 8 kW block is energized.
  big.in.gfms[0].h_s = 10.0;
  r = planStep(big.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  EXPECT_TRUE(everEnergized(r.plan, 1));
}

TEST(milp_nadir, BlockTooBigForNadirLimitWaits) {
  // 8 kW fixed step = 1.2 Hz nadir deviation > 0.75 Hz.
  auto big = stepFeeder(4.0, 4.0);
  big.in.gfms[0].nadir_max_dev_hz = 0.75;
  auto r = planStep(big.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  EXPECT_FALSE(everEnergized(r.plan, 1));
  auto flexible = stepFeeder(0.0, 4.0);
  flexible.in.gfms[0].nadir_max_dev_hz = 0.75;
  r = planStep(flexible.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  EXPECT_TRUE(everEnergized(r.plan, 1));
  for (int k = 0; k < 6; ++k) EXPECT_LE(std::abs(r.plan.gfms[0].nadir_dev_hz[k]), 0.75 + 1e-7);
  // Larger damping + droop make the same step acceptable: 8 * 60 * 1.5 / (30 * 40) = 0.6 Hz.
  big.in.gfms[0].droop_pu = 40.0;
  big.in.gfms[0].qss_max_dev_hz = 3.0;
  r = planStep(big.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  EXPECT_TRUE(everEnergized(r.plan, 1));
}

// Drop_frequency / Frequency_boundary / synchronization: f = 60 (1 - P/(S (D+k_f))) + shift.
TEST(milp_frequency, DroopFrequencyAndQssBound) {
  auto f = stepFeeder(0.0, 10.0);
  f.in.gfms[0].qss_max_dev_hz = 1.0;  // P <= 1 * 30 * 20 / 60 = 10 kW
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  double pmax = 0.0;
  for (int k = 0; k < 6; ++k) {
    double p = 0.0;
    for (int q = 0; q < 3; ++q) p += r.plan.gfms[0].p_kw[q][k];
    pmax = std::max(pmax, p);
    EXPECT_NEAR(r.plan.gfms[0].f_hz[k], 60.0 * (1.0 - p / (30.0 * 20.0)) + r.plan.gfms[0].shift_hz[k], 1e-6);
    EXPECT_LE(p, 10.0 + 1e-6);
  }
  EXPECT_NEAR(pmax, 10.0, 1e-4);  // the QSS bound binds (houses want 20 kW)
}

// battery ch_dis: E[k] = E[k-1] - dt sum_p P[k]; an empty battery stops serving.
TEST(milp_battery, EnergyBalanceAndLimit) {
  auto f = stepFeeder(0.0, 4.0);
  f.in.gfms[0].e_max_kwh = 3.0;
  f.in.gfms[0].e_now_kwh = 3.0;
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  double e = 3.0;
  for (int k = 0; k < 6; ++k) {
    double p = 0.0;
    for (int q = 0; q < 3; ++q) p += r.plan.gfms[0].p_kw[q][k];
    e -= 0.25 * p;
    EXPECT_NEAR(r.plan.gfms[0].e_kwh[k], e, 3e-6);
    EXPECT_GE(r.plan.gfms[0].e_kwh[k], -1e-7);
  }
  EXPECT_NEAR(r.plan.servedEnergyKwh(), 3.0, 1e-4);  // all the energy there is
}

// The scenario's SOC floor: the battery serves only what lies above it.
TEST(milp_battery, SocFloorBinds) {
  auto f = stepFeeder(0.0, 4.0);
  f.in.gfms[0].e_max_kwh = 10.0;
  f.in.gfms[0].e_now_kwh = 5.0;
  f.in.gfms[0].e_min_kwh = 3.0;  // soc_min 0.3
  const auto r = planStep(f.in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
  for (int k = 0; k < 6; ++k) EXPECT_GE(r.plan.gfms[0].e_kwh[k], 3.0 - 1e-6) << "k " << k + 1;
  EXPECT_NEAR(r.plan.servedEnergyKwh(), 2.0, 1e-4);  // 5 - 3 kWh, not 5
  // Already below the floor: nothing is served, and the plan is still found.
  f.in.gfms[0].e_now_kwh = 2.0;
  const auto low = planStep(f.in);
  ASSERT_EQ(low.outcome.status, SolveStatus::Optimal);
  EXPECT_NEAR(low.plan.servedEnergyKwh(), 0.0, 1e-4);
}

// Drop_voltage / Voltage_boundary and LinDist3Flow's drop on a real line.
TEST(milp_lindist, GfmVoltageAndLineDrop) {
  SmallFeeder f(2);
  const int g = f.block("G", true, 0);
  const int ng = f.bus("g", g, true), n1 = f.bus("1", g), n2 = f.bus("2", g);
  const int l1 = f.line(ng, n1, 0.5, 0.8);
  f.line(n1, n2, 0.3, 0.2);
  f.gfm("BESS1", ng, 30.0).v_ref_pu = 1.0;
  f.geiHouse("h1", n2, 9.0, 9.0).kvar_per_kw = 0.5;
  const auto model = buildBlackStartModel(f.in);
  const auto o = solveWithCbc(model.milp, solveOptionsFrom(f.in.options));
  ASSERT_EQ(o.status, SolveStatus::Optimal);
  const auto& ix = model.index;
  const double zb = 4.16 * 4.16 * 1000.0 / 1000.0, sb = 1000.0 / 3.0;
  for (int p = 0; p < 3; ++p) {
    const double s = ModelIndex::kVScale;
    const double vg = o.x[ix.bus_v_pu2[ng][p][0]] / s, v1 = o.x[ix.bus_v_pu2[n1][p][0]] / s;
    EXPECT_NEAR(vg, 1.0 + o.x[ix.gfm[0].dv_pu2[0]] / s, 1e-7);
    EXPECT_LE(std::abs(vg - 1.0), 0.1025 + 1e-9);
    // 3 kW + 1.5 kvar per phase flow through both lines (lossless).
    EXPECT_NEAR(o.x[ix.line_p_kw[l1][p][0]], 3.0, 1e-6);
    EXPECT_NEAR(o.x[ix.line_q_kvar[l1][p][0]], 1.5, 1e-6);
    const double drop = 2.0 * (0.5 / zb * 3.0 / sb + 0.8 / zb * 1.5 / sb);
    EXPECT_NEAR(vg - v1, drop, 1e-9);
    EXPECT_GE(v1, 0.9025 - 1e-9);
  }
}

// A switch line that is a real line segment (six of IEEE 123's switches) keeps its drop:
// with S1 closed the house's bus sits below the GFM's by the line's drop; with the
// switch modelled at negligible impedance it would not.
TEST(milp_lindist, SwitchLineImpedanceChangesTheDrop) {
  SmallFeeder f(2);
  const int g = f.block("G", true, 0), d = f.block("D", true, 0);
  const int ng = f.bus("g", g, true), nd = f.bus("d", d);
  const int sw = f.sw("S1", SwitchKind::Esw, ng, nd, true);
  int l = -1;
  for (std::size_t i = 0; i < f.in.network.lines.size(); ++i)
    if (f.in.network.lines[i].switch_index == sw) l = static_cast<int>(i);
  ASSERT_GE(l, 0);
  for (int p = 0; p < 3; ++p) {
    f.in.network.lines[l].rbar_ohm[p][p] = 0.5;
    f.in.network.lines[l].xbar_ohm[p][p] = 0.8;
  }
  f.gfm("BESS1", ng, 30.0).v_ref_pu = 1.0;
  f.geiHouse("h1", nd, 9.0, 9.0).kvar_per_kw = 0.5;
  const auto model = buildBlackStartModel(f.in);
  const auto o = solveWithCbc(model.milp, solveOptionsFrom(f.in.options));
  ASSERT_EQ(o.status, SolveStatus::Optimal) << describe(o);
  const auto& ix = model.index;
  const double zb = 4.16 * 4.16 * 1000.0 / 1000.0, sb = 1000.0 / 3.0, s = ModelIndex::kVScale;
  const double drop = 2.0 * (0.5 / zb * 3.0 / sb + 0.8 / zb * 1.5 / sb);
  for (int p = 0; p < 3; ++p) {
    EXPECT_NEAR(o.x[ix.line_p_kw[l][p][0]], 3.0, 1e-6);
    EXPECT_NEAR((o.x[ix.bus_v_pu2[ng][p][0]] - o.x[ix.bus_v_pu2[nd][p][0]]) / s, drop, 1e-9);
  }
}

// A bus's v stays in the voltage band energized or not (a dead bus's v is seen only by
// its switch lines' relaxed rows), so a switch line's Power_voltage big-M is the band's
// width, 0.2 pu^2, not its top: fractional switches in the LP relaxation gain 5.5x less.
TEST(milp_lindist, SwitchLineBigMIsTheVoltageBandWidth) {
  SmallFeeder f(3);
  const int g = f.block("G", true, 0);
  const int d = f.block("D");
  const int ng = f.bus("g", g, true), nd = f.bus("d", d);
  f.sw("S1", SwitchKind::Esw, ng, nd);
  f.gfm("BESS1", ng, 30.0);
  f.geiHouse("h1", nd, 3.0, 3.0);
  const auto model = buildBlackStartModel(f.in);
  const double s = ModelIndex::kVScale;
  for (int p = 0; p < 3; ++p)
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(model.milp.columns[model.index.bus_v_pu2[nd][p][k]].lb, 0.9025 * s, 1e-12);
      EXPECT_NEAR(model.milp.columns[model.index.bus_v_pu2[nd][p][k]].ub, 1.1025 * s, 1e-12);
    }
  int rows = 0;
  for (const auto& row : model.milp.rows) {
    if (row.name.rfind("Power_voltage_", 0) != 0) continue;
    for (const auto& t : row.terms)
      for (int k = 0; k < 3; ++k)
        if (t.col == model.index.sw_closed[0][k]) {
          EXPECT_NEAR(std::abs(t.coef), 0.2 * s, 1e-9) << row.name;
          ++rows;
        }
  }
  EXPECT_EQ(rows, 2 * 3 * 3);  // both sides, three phases, three intervals
  // And the optimum still closes S1 and serves the house at the GFM's voltage less the
  // switch line's own drop (SmallFeeder's switch lines: 0.001 ohm; 1 kW + 0.2 kvar a phase).
  const auto o = solveWithCbc(model.milp, solveOptionsFrom(f.in.options));
  ASSERT_EQ(o.status, SolveStatus::Optimal) << describe(o);
  EXPECT_GT(o.x[model.index.sw_closed[0][2]], 0.5);
  const double zb = 4.16 * 4.16 * 1000.0 / 1000.0, sb = 1000.0 / 3.0;
  const double drop = 2.0 * (0.001 / zb) * (1.0 + 0.2) / sb;
  EXPECT_NEAR(o.x[model.index.bus_v_pu2[ng][0][2]] - o.x[model.index.bus_v_pu2[nd][0][2]], drop * s, 1e-7);
}

// A regulator: v_to = ratio^2 v_from - drop.
TEST(milp_lindist, RegulatorRatio) {
  SmallFeeder f(1);
  const int g = f.block("G", true, 0);
  const int ng = f.bus("g", g, true), n1 = f.bus("1", g);
  const int l = f.line(ng, n1, 0.0, 0.0);
  f.in.network.lines[l].v_ratio = {1.025, 1.0, 0.975};
  f.gfm("BESS1", ng, 30.0);
  f.geiHouse("h1", n1, 3.0, 3.0);
  const auto model = buildBlackStartModel(f.in);
  const auto o = solveWithCbc(model.milp, solveOptionsFrom(f.in.options));
  ASSERT_EQ(o.status, SolveStatus::Optimal);
  const double s = ModelIndex::kVScale;
  for (int p = 0; p < 3; ++p) {
    const double r = f.in.network.lines[l].v_ratio[p];
    EXPECT_NEAR(o.x[model.index.bus_v_pu2[n1][p][0]] / s, r * r * o.x[model.index.bus_v_pu2[ng][p][0]] / s, 1e-8);
  }
}

}  // namespace
}  // namespace gei::milp
