// The closed-form step response and the MPC's algebraic formulas, checked against each
// other and against hand calculations.
#include <gtest/gtest.h>

#include "common/core/Error.h"
#include "common/dynamics/VsgAlgebra.h"
#include "common/dynamics/VsgStepResponse.h"

namespace gei::dynamics {
namespace {

VsgParams make(double h, double d, double kf, double tg) {
  VsgParams p;
  p.inertia_h_s = h;
  p.damping_pu = d;
  p.droop_pu = kf;
  p.governor_tau_s = tg;
  return p;
}

TEST(dynamics_VsgAlgebra, FormulasByHand) {
  const VsgParams p;  // 24.5 kVA, H 5, D 20, k_f 100
  // 2.45 kW = 0.1 pu: QSS -60 * 0.1 / 120 = -0.05 Hz; RoCoF -60 * 0.1 / 10 = -0.6 Hz/s.
  EXPECT_NEAR(qssDeviationHz(2.45, p), -0.05, 1e-12);
  EXPECT_NEAR(rocofHzPerS(2.45, p), -0.6, 1e-12);
  EXPECT_NEAR(nadirDeviationHz(2.45, p), -0.05 * (1.0 + nadirFactorGamma(p)), 1e-12);
  // synchronization: 4.9 kW (0.2 pu) -> 60 (1 - 0.2/120) = 59.9 Hz, shift adds.
  EXPECT_NEAR(qssFrequencyHz(4.9, p), 59.9, 1e-12);
  EXPECT_NEAR(qssFrequencyHz(4.9, p, 0.15), 60.05, 1e-12);
  EXPECT_NEAR(qssFrequencyHz(4.9, p, 0.0, 4.9), 60.0, 1e-12);
}

TEST(dynamics_VsgAlgebra, DefaultGammaFromHandDerivation) {
  // wn^2 = 120 / 5 = 24, sigma = (2 + 2) / 2 = 2, wd = sqrt(20); c = (2 - 12) / wd.
  // Peak where tan(wd t) = -12 / (2 c + wd), first positive root.
  const double wd = std::sqrt(20.0), c = -10.0 / wd, a = 2.0 * c + wd, b = 12.0;
  const double tp = (std::acos(-1.0) - std::atan2(b, a)) / wd;
  const double gamma = -std::exp(-2.0 * tp) * (std::cos(wd * tp) + c * std::sin(wd * tp));
  const VsgStepResponse r(VsgParams{}, 1.0);
  EXPECT_NEAR(r.nadirTime_s(), tp, 1e-12);
  EXPECT_NEAR(nadirFactorGamma(VsgParams{}), gamma, 1e-12);
  EXPECT_NEAR(gamma, 1.1076, 1e-4);  // the governor zero makes a large overshoot
  EXPECT_NEAR(r.dampingRatio(), 2.0 / std::sqrt(24.0), 1e-12);
}

// Under-, critically and over-damped parameter sets (the latter two with an overshoot
// caused by the zero of the droop loop).
const VsgParams kCases[] = {make(5, 20, 40, 0.5), make(2, 5, 20, 1.0), make(5, 40, 5, 0.5),
                            make(5, 60, 10, 0.5), make(5, 200, 10, 0.5)};

TEST(dynamics_VsgStepResponse, RateIsDerivativeOfDeviation) {
  for (const auto& p : kCases) {
    const VsgStepResponse r(p, 5.0);
    EXPECT_NEAR(r.deviationHz(0.0), 0.0, 1e-12);
    EXPECT_NEAR(r.rocofHzPerS(0.0), rocofHzPerS(5.0, p), 1e-9);
    EXPECT_NEAR(r.deviationHz(1e4), qssDeviationHz(5.0, p), 1e-12);
    for (double t = 0.01; t < 10.0; t += 0.37) {
      const double h = 1e-6;
      const double numeric = (r.deviationHz(t + h) - r.deviationHz(t - h)) / (2 * h);
      EXPECT_NEAR(r.rocofHzPerS(t), numeric, 1e-6) << "t=" << t;
    }
  }
}

TEST(dynamics_VsgStepResponse, NadirIsTheExtremum) {
  for (const auto& p : kCases) {
    const VsgStepResponse r(p, 5.0);
    double most = 0.0;  // most negative deviation found on a fine grid
    for (double t = 0.0; t < 60.0; t += 1e-3) most = std::min(most, r.deviationHz(t));
    EXPECT_NEAR(r.nadirDeviationHz(), most, 1e-6 * std::abs(most));
    if (std::isfinite(r.nadirTime_s())) {
      EXPECT_NEAR(r.rocofHzPerS(r.nadirTime_s()), 0.0, 1e-9);
    }
  }
}

TEST(dynamics_VsgStepResponse, DampingCases) {
  EXPECT_LT(VsgStepResponse(kCases[0], 1.0).dampingRatio(), 1.0);
  EXPECT_DOUBLE_EQ(VsgStepResponse(kCases[2], 1.0).dampingRatio(), 1.0);
  // Critically damped, kc = 3 - 4.5 = -1.5: peak at 4.5 / (3 * 1.5) = 1 s.
  EXPECT_NEAR(VsgStepResponse(kCases[2], 1.0).nadirTime_s(), 1.0, 1e-12);
  EXPECT_GT(VsgStepResponse(kCases[3], 1.0).dampingRatio(), 1.0);
  EXPECT_GT(nadirFactorGamma(kCases[3]), 0.0);
  // Strong damping with the zero slower than both poles: monotone, gamma = 0.
  EXPECT_FALSE(std::isfinite(VsgStepResponse(make(5, 20, 0, 0.5), 1.0).nadirTime_s()));
  EXPECT_EQ(nadirFactorGamma(make(5, 20, 0, 0.5)), 0.0);
}

TEST(dynamics_VsgStepResponse, LoadDecreaseMirrors) {
  const VsgStepResponse up(VsgParams{}, 3.0), down(VsgParams{}, -3.0);
  EXPECT_NEAR(up.nadirDeviationHz(), -down.nadirDeviationHz(), 1e-12);
  EXPECT_GT(down.deviationHz(0.5), 0.0);
}

TEST(dynamics_VsgParams, RejectsBadParameters) {
  EXPECT_THROW(validate(make(0, 20, 40, 0.5), "x"), InputError);
  EXPECT_THROW(validate(make(5, -1, 40, 0.5), "x"), InputError);
  EXPECT_THROW(validate(make(5, 0, 0, 0.5), "x"), InputError);
  EXPECT_THROW(validate(make(5, 20, 40, 0), "x"), InputError);
  try {
    validate(make(5, 20, 40, 0), "scenario.yaml: gfm BESS1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("BESS1"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("governor_tau_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace gei::dynamics
