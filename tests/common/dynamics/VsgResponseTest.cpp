// The closed form of a load step and a reference shift together (VsgResponse.h) against
// the time-domain simulation grid_sim integrates, and the MILP's rows built from it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/dynamics/IslandSimulator.h"
#include "common/dynamics/VsgResponse.h"

namespace gei::dynamics {
namespace {

VsgParams make(double h, double d, double k, double tg) { return {24.5, h, d, k, tg}; }
// Under-damped (the default scenario's), lightly damped, over-damped.
const VsgParams kCases[] = {VsgParams{}, make(2.0, 5.0, 50.0, 0.8), make(8.0, 150.0, 20.0, 0.1)};

// One GFM settled at 8 kW with a shift of `s0`, then at t = 0 its load steps by dp and
// its reference by ds.
IslandSimResult simulate(const VsgParams& p, double dp, double s0, double ds) {
  IslandSimOptions o;
  o.duration_s = 120.0;
  o.dt_s = 0.001;
  const std::vector<GfmUnit> before{{"G", p, 0.0, s0}}, after{{"G", p, 0.0, s0 + ds}};
  const auto start = steadyState(before, 8.0, o);
  return simulateIsland(after, start, {{0.0, 8.0 + dp}}, o);
}

TEST(dynamics_VsgResponse, MatchesTheSimulationOverAGridOfStepsAndShifts) {
  // Tolerance: 0.2 % of the excursion (the 1 ms integration grid samples the extremum).
  for (const auto& p : kCases)
    for (double dp : {-8.0, -3.0, 0.0, 2.0, 6.0, 10.0})
      for (double ds : {-0.3, -0.1, 0.0, 0.1, 0.25}) {
        const VsgResponse a(p, dp, ds);
        const auto r = simulate(p, dp, 0.05, ds);
        const double scale = std::max(1e-6, a.highestHz() - a.lowestHz());
        SCOPED_TRACE("H " + std::to_string(p.inertia_h_s) + " dp " + std::to_string(dp) + " ds " + std::to_string(ds));
        EXPECT_NEAR(r.f_min_hz - r.f_start_hz, a.lowestHz(), 2e-3 * scale);
        EXPECT_NEAR(r.f_max_hz - r.f_start_hz, a.highestHz(), 2e-3 * scale);
        EXPECT_NEAR(r.f_end_hz - r.f_start_hz, a.qssDeviationHz(), 1e-6 + 1e-4 * scale);
        EXPECT_NEAR(r.rocof_max_hz_s, a.peakRateHzPerS(), 1e-3 * std::abs(a.peakRateHzPerS()) + 1e-6);
      }
}

TEST(dynamics_VsgResponse, AShiftHasARateAtOnceAndItsOwnOvershoot) {
  const VsgParams p;
  const VsgResponse shift(p, 0.0, -0.3);
  // d_shift D / (2 H) at t = 0+: the paper's RoCoF row, which sees only dP, misses it.
  EXPECT_NEAR(shift.rateHzPerS(0.0), -0.3 * p.damping_pu / (2.0 * p.inertia_h_s), 1e-12);
  // The old rule, nadir = (1 + gamma) of the shift, is not the shift's response.
  const double gamma = VsgResponse(p, 1.0, 0.0).lowestHz() / VsgResponse(p, 1.0, 0.0).qssDeviationHz() - 1.0;
  EXPECT_GT(std::abs(shift.lowestHz() - (1.0 + gamma) * -0.3), 0.01);
  // A load increase with a raised reference: the load's dip comes before the shift's
  // rise, so the two do not cancel at the nadir.
  const VsgResponse both(p, 6.0, 0.2);
  const double old_rule = VsgResponse(p, 6.0, 0.0).lowestHz() + (1.0 + gamma) * 0.2;
  EXPECT_LT(both.lowestHz(), old_rule - 0.05);
}

TEST(dynamics_VsgResponse, RowPointsAreNeverOptimistic) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& p : kCases) {
    const auto dev = responseHull(p, ResponseQuantity::kDeviation);
    const auto rate = responseHull(p, ResponseQuantity::kRate);
    EXPECT_EQ(dev.size(), 32u);
    // The curve's extent per axis: the rows' slack is bounded relative to it.
    double su = 0.0, sv = 0.0;
    for (double t = 0.0; t < 200.0; t += 0.01) {
      su = std::max(su, std::abs(VsgResponse(p, 1.0, 0.0).deviationHz(t)));
      sv = std::max(sv, std::abs(VsgResponse(p, 0.0, 1.0).deviationHz(t)));
    }
    double worst = 0.0;
    for (int i = 0; i < 3000; ++i) {
      const double dp = 15.0 * u(rng), ds = 0.4 * u(rng);
      const VsgResponse a(p, dp, ds);
      double lo = 1e9, hi = -1e9, peak = 0.0;
      for (const auto& q : dev) lo = std::min(lo, q.per_kw * dp + q.per_hz * ds), hi = std::max(hi, q.per_kw * dp + q.per_hz * ds);
      for (const auto& q : rate) peak = std::max(peak, std::abs(q.per_kw * dp + q.per_hz * ds));
      EXPECT_LE(lo, a.lowestHz() + 1e-12);
      EXPECT_GE(hi, a.highestHz() - 1e-12);
      EXPECT_GE(peak, std::abs(a.peakRateHzPerS()) - 1e-12);
      worst = std::max(worst, (a.lowestHz() - lo) / (std::abs(dp) * su + std::abs(ds) * sv));
    }
    // What the rows give away (measured: 0.9, 2.8 and 1.6 % of the largest excursion for
    // the three cases at 32 sides); the safety property is the checks above.
    EXPECT_LT(worst, 0.05) << "the rows give away more than 5 % of the largest excursion";
  }
}

}  // namespace
}  // namespace gei::dynamics
