// The time-domain island simulation against the closed form of the same model, the
// MPC's algebraic predictions, and conservation laws.
#include <gtest/gtest.h>

#include <numeric>

#include "common/core/Error.h"
#include "common/dynamics/IslandSimulator.h"
#include "common/dynamics/VsgAlgebra.h"
#include "common/dynamics/VsgStepResponse.h"

namespace gei::dynamics {
namespace {

GfmUnit unit(const std::string& name, double h = 5, double d = 20, double kf = 40,
             double tg = 0.5) {
  GfmUnit g;
  g.name = name;
  g.params.inertia_h_s = h;
  g.params.damping_pu = d;
  g.params.droop_pu = kf;
  g.params.governor_tau_s = tg;
  return g;
}

IslandSimOptions opts(double duration_s, double dt_s = 0.01) {
  IslandSimOptions o;
  o.duration_s = duration_s;
  o.dt_s = dt_s;
  return o;
}

// Single GFM, step load: simulated nadir and RoCoF within 2 % of the closed form (the
// brief's acceptance), and in fact much closer; checked for several damping regimes.
TEST(dynamics_IslandSimulator, SingleGfmStepMatchesAnalytic) {
  const std::vector<GfmUnit> cases = {unit("k40"), unit("scenario", 5, 20, 100, 0.5),
                                      unit("light", 2, 5, 20, 1.0), unit("critical", 5, 40, 5, 0.5),
                                      unit("over", 5, 60, 10, 0.5)};
  for (const auto& g : cases) {
    SCOPED_TRACE(g.name);
    const std::vector<GfmUnit> island = {g};
    const double p0 = 4.0, p1 = 11.5;  // kW: a 7.5 kW (0.31 pu) pickup
    const auto o = opts(60.0);
    const auto r = simulateIsland(island, steadyState(island, p0, o), {{0.0, p1}}, o);
    ASSERT_EQ(r.status, SimStatus::kOk);
    const VsgStepResponse a(g.params, p1 - p0);

    const double sim_nadir = r.f_min_hz - r.f_start_hz;
    EXPECT_NEAR(sim_nadir, a.nadirDeviationHz(), 0.02 * std::abs(a.nadirDeviationHz()));
    EXPECT_NEAR(sim_nadir, a.nadirDeviationHz(), 1e-4 * std::abs(a.nadirDeviationHz()));
    EXPECT_NEAR(r.rocof_max_hz_s, rocofHzPerS(p1 - p0, g.params),
                0.02 * std::abs(rocofHzPerS(p1 - p0, g.params)));
    EXPECT_NEAR(r.rocof_max_hz_s, a.rocofHzPerS(0.0), 1e-9);
    // The 100 ms relay window sees the average slope over the first window.
    const double window_analytic = a.deviationHz(0.1) / 0.1;
    EXPECT_NEAR(r.rocof_window_hz_s, window_analytic, 0.02 * std::abs(window_analytic));
    EXPECT_LT(std::abs(r.rocof_window_hz_s), std::abs(r.rocof_max_hz_s));
    if (std::isfinite(a.nadirTime_s())) {
      EXPECT_NEAR(r.t_f_min_s, a.nadirTime_s(), 0.011);
    }
    // The nadir factor gamma of nad_frequency equals the simulated overshoot.
    const double gamma_sim = sim_nadir / (r.f_end_hz - r.f_start_hz) - 1.0;
    EXPECT_NEAR(gamma_sim, nadirFactorGamma(g.params), 1e-3);
  }
}

TEST(dynamics_IslandSimulator, TraceFollowsClosedForm) {
  const std::vector<GfmUnit> island = {unit("BESS1")};
  auto o = opts(10.0, 0.005);
  o.trace_every_s = 0.05;
  const auto r = simulateIsland(island, steadyState(island, 2.0, o), {{0.0, 9.0}}, o);
  const VsgStepResponse a(island[0].params, 7.0);
  ASSERT_GT(r.trace.size(), 150u);
  for (const auto& pt : r.trace) {
    EXPECT_NEAR(pt.f_hz - r.f_start_hz, a.deviationHz(pt.t_s), 1e-7) << pt.t_s;
    if (pt.t_s > 0) {
      EXPECT_NEAR(pt.rocof_hz_s, a.rocofHzPerS(pt.t_s), 1e-6) << pt.t_s;
    }
  }
}

// QSS at the end of a 15-minute interval matches Drop_frequency and synchronization.
TEST(dynamics_IslandSimulator, QssMatchesDropFrequency) {
  const std::vector<GfmUnit> island = {unit("BESS1")};
  const auto o = opts(900.0);
  const auto r = simulateIsland(island, steadyState(island, 3.0, o), {{0.0, 10.35}}, o);
  EXPECT_NEAR(r.f_end_hz - r.f_start_hz, qssDeviationHz(7.35, island[0].params), 1e-9);
  EXPECT_NEAR(r.f_end_hz, qssFrequencyHz(10.35, island[0].params), 1e-9);
  EXPECT_NEAR(r.gfms[0].p_end_kw, 10.35, 1e-9);
}

TEST(dynamics_IslandSimulator, ShiftMovesQssByTheShift) {
  std::vector<GfmUnit> island = {unit("BESS1")};
  const auto o = opts(900.0);
  const auto before = steadyState(island, 12.0, o);
  island[0].f_shift_hz = 0.25;  // the reference shift takes effect at t = 0
  const auto r = simulateIsland(island, before, {{0.0, 12.0}}, o);
  EXPECT_NEAR(r.f_end_hz - r.f_start_hz, 0.25, 1e-9);
  EXPECT_NEAR(r.f_end_hz, qssFrequencyHz(12.0, island[0].params, 0.25), 1e-9);
  EXPECT_NEAR(r.gfms[0].p_end_kw, 12.0, 1e-9);  // same load, same output
  EXPECT_GT(r.f_max_hz, r.f_end_hz);            // the reference step overshoots too
}

// Two islands at different frequencies merge: one frequency, converging to the combined
// droop QSS, the load shared by S_i (D_i + k_fi), outputs summing to the load throughout.
TEST(dynamics_IslandSimulator, MergedIslandsShareOneFrequency) {
  std::vector<GfmUnit> a = {unit("BESS1")};
  std::vector<GfmUnit> b = {unit("BESS2", 4, 15, 30, 0.3)};
  b[0].params.s_rated_kva = 30.0;
  const auto o = opts(900.0);
  const auto sa = steadyState(a, 14.0, o), sb = steadyState(b, 6.0, o);
  ASSERT_GT(std::abs(sa.f_hz - sb.f_hz), 0.1);  // really two different frequencies

  std::vector<GfmUnit> merged = a;
  merged.insert(merged.end(), b.begin(), b.end());
  const auto s0 = mergeStates(a, sa, b, sb);
  const double ma = 5 * 24.5, mb = 4 * 30.0;  // H S
  EXPECT_NEAR(s0.f_hz, (ma * sa.f_hz + mb * sb.f_hz) / (ma + mb), 1e-12);

  auto ot = o;
  ot.trace_every_s = 0.02;
  const auto r = simulateIsland(merged, s0, {{0.0, 20.0}, {300.0, 23.0}}, ot);
  ASSERT_EQ(r.status, SimStatus::kOk);
  std::vector<double> p_qss;
  const double f_qss = mergedQssFrequencyHz(merged, 23.0, &p_qss);
  EXPECT_NEAR(r.f_end_hz, f_qss, 1e-9);
  EXPECT_NEAR(r.gfms[0].p_end_kw, p_qss[0], 1e-7);
  EXPECT_NEAR(r.gfms[1].p_end_kw, p_qss[1], 1e-7);
  // Shares in proportion to S (D + k_f): 24.5 * 60 vs 30 * 45.
  EXPECT_NEAR(p_qss[0] / p_qss[1], (24.5 * 60) / (30.0 * 45), 1e-9);
  for (const auto& pt : r.trace) {
    const double load = pt.t_s < 300.0 ? 20.0 : 23.0;
    EXPECT_NEAR(pt.p_e_kw[0] + pt.p_e_kw[1], load, 1e-9) << pt.t_s;
  }
  // Energy: the GFMs together deliver exactly the load's energy.
  const double e_load = (20.0 * 300 + 23.0 * 600) / 3600.0;
  EXPECT_NEAR(r.gfms[0].energy_kwh + r.gfms[1].energy_kwh, e_load, 1e-9);
  // The 3 kW step at 300 s on the merged island: RoCoF set by the summed inertia.
  EXPECT_NEAR(r.rocof_max_hz_s, -60.0 * 3.0 / (2 * (ma + mb)), 1e-6);
}

// A merged island of GFMs with one T_g is exactly the equivalent second-order VSG.
TEST(dynamics_IslandSimulator, MergedIslandMatchesEquivalentVsg) {
  std::vector<GfmUnit> g = {unit("BESS1", 5, 20, 100, 0.5), unit("BESS2", 3, 10, 60, 0.5)};
  g[1].params.s_rated_kva = 40.0;
  const auto eq = equivalentVsg(g);
  ASSERT_TRUE(eq.exact);
  EXPECT_NEAR(eq.params.s_rated_kva, 64.5, 1e-12);
  EXPECT_NEAR(eq.params.inertia_h_s, (5 * 24.5 + 3 * 40) / 64.5, 1e-12);
  const auto o = opts(60.0, 0.005);
  const auto r = simulateIsland(g, steadyState(g, 20.0, o), {{0.0, 35.0}}, o);
  const VsgStepResponse a(eq.params, 15.0);
  EXPECT_NEAR(r.f_min_hz - r.f_start_hz, a.nadirDeviationHz(),
              1e-4 * std::abs(a.nadirDeviationHz()));
  EXPECT_NEAR(r.rocof_max_hz_s, a.rocofHzPerS(0.0), 1e-9);
  EXPECT_NEAR(r.f_end_hz - r.f_start_hz, a.qssDeviationHz(), 1e-9);
  g[1].params.governor_tau_s = 0.3;
  EXPECT_FALSE(equivalentVsg(g).exact);
}

TEST(dynamics_IslandSimulator, MergedWithReferenceShiftsMatchesCombinedSynchronization) {
  std::vector<GfmUnit> g = {unit("BESS1"), unit("BESS2")};
  g[0].f_shift_hz = 0.2;
  const auto o = opts(900.0);
  const auto r = simulateIsland(g, IslandState{59.7, {10.0, 8.0}}, {{0.0, 18.0}}, o);
  std::vector<double> p;
  EXPECT_NEAR(r.f_end_hz, mergedQssFrequencyHz(g, 18.0, &p), 1e-9);
  // Equal units: the shifted one carries more; the QSS moved by half the shift.
  EXPECT_NEAR(r.f_end_hz, qssFrequencyHz(9.0, g[0].params) + 0.1, 1e-9);
  EXPECT_GT(r.gfms[0].p_end_kw, r.gfms[1].p_end_kw);
}

TEST(dynamics_IslandSimulator, EnergyAndPhaseAtSteadyState) {
  const std::vector<GfmUnit> island = {unit("BESS1")};
  const auto o = opts(900.0);
  const auto s = steadyState(island, 10.0, o);
  const auto r = simulateIsland(island, s, {{0.0, 10.0}}, o);
  EXPECT_NEAR(r.gfms[0].energy_kwh, 2.5, 1e-9);
  EXPECT_NEAR(r.f_min_hz, r.f_max_hz, 1e-9);
  EXPECT_NEAR(r.phase_advance_deg, 360.0 * (s.f_hz - 60.0) * 900.0, 1e-6);
}

TEST(dynamics_IslandSimulator, TgIslandHoldsNominalFrequency) {
  std::vector<GfmUnit> g = {unit("BESS1"), unit("BESS2")};
  g[0].p_set_kw = 5.0;
  auto o = opts(900.0);
  o.tg_connected = true;
  const auto r = simulateIsland(g, IslandState{59.8, {12.0, 12.0}}, {{0.0, 40.0}}, o);
  EXPECT_EQ(r.f_min_hz, 60.0);
  EXPECT_EQ(r.f_end_hz, 60.0);
  EXPECT_EQ(r.rocof_max_hz_s, 0.0);
  EXPECT_NEAR(r.gfms[0].p_end_kw, 5.0, 1e-9);
  EXPECT_NEAR(r.gfms[1].p_end_kw, 0.0, 1e-9);
  EXPECT_NEAR(r.tg_p_end_kw, 35.0, 1e-9);
  EXPECT_NEAR(r.tg_energy_kwh + r.gfms[0].energy_kwh + r.gfms[1].energy_kwh, 10.0, 1e-9);
}

TEST(dynamics_IslandSimulator, TgAloneCarriesTheLoad) {
  auto o = opts(900.0);
  o.tg_connected = true;
  const auto r = simulateIsland({}, steadyState({}, 0.0, o), {{0.0, 30.0}, {450.0, 10.0}}, o);
  EXPECT_EQ(r.f_end_hz, 60.0);
  EXPECT_NEAR(r.tg_p_end_kw, 10.0, 1e-12);
  EXPECT_NEAR(r.tg_energy_kwh, (30.0 * 450 + 10.0 * 450) / 3600.0, 1e-9);
}

TEST(dynamics_IslandSimulator, LoadStepOffTheGridTakesEffectAtNextInstant) {
  const std::vector<GfmUnit> island = {unit("BESS1")};
  auto o = opts(100.0, 0.01);
  const auto r =
      simulateIsland(island, steadyState(island, 2.0, o), {{0.0, 2.0}, {40.004, 6.0}}, o);
  EXPECT_NEAR(r.t_f_min_s - 40.01, VsgStepResponse(island[0].params, 4.0).nadirTime_s(), 0.011);
}

TEST(dynamics_IslandSimulator, RejectsBadInput) {
  const std::vector<GfmUnit> island = {unit("BESS1")};
  const IslandState s{60.0, {0.0}};
  EXPECT_THROW(simulateIsland(island, s, {{0.0, 1.0}}, opts(900.0, 0.02)), InputError);
  EXPECT_THROW(simulateIsland(island, s, {{1.0, 1.0}}, opts(900.0)), InputError);
  EXPECT_THROW(simulateIsland(island, s, {{0.0, 1.0}, {2000.0, 1.0}}, opts(900.0)), InputError);
  EXPECT_THROW(simulateIsland(island, IslandState{60.0, {}}, {{0.0, 1.0}}, opts(900.0)),
               InputError);
  EXPECT_THROW(simulateIsland({}, IslandState{60.0, {}}, {{0.0, 1.0}}, opts(900.0)), InputError);
  auto bad = island;
  bad[0].params.inertia_h_s = -1;
  EXPECT_THROW(simulateIsland(bad, s, {{0.0, 1.0}}, opts(900.0)), InputError);
}

}  // namespace
}  // namespace gei::dynamics
