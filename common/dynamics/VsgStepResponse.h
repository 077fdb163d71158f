#pragma once
// Closed-form response of one VSG (VsgParams.h) to a step dP of its electrical load at
// t = 0 from equilibrium. With x = dw / dw_qss, the model gives
//   X(s) = wn^2 (1 + s T_g) / (s (s^2 + 2 sigma s + wn^2)),
//   wn^2 = (D + k_f) / (2 H T_g),   2 sigma = 1 / T_g + D / (2 H),
// a second-order system with a zero at -1/T_g; the zero is why the nadir overshoots the
// QSS deviation even when the poles are well damped. Header-only so that the MPC can use
// it (through VsgAlgebra.h) without linking grid_sim.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/dynamics/VsgParams.h"

namespace gei::dynamics {

class VsgStepResponse {
 public:
  // dp_kw > 0 is a load increase (frequency falls).
  VsgStepResponse(const VsgParams& p, double dp_kw, double f_nom_hz = kNominalFrequencyHz)
      : tg_(p.governor_tau_s) {
    validate(p, "VsgStepResponse");
    const double k = p.damping_pu + p.droop_pu;
    qss_hz_ = -f_nom_hz * dp_kw / (p.s_rated_kva * k);
    wn2_ = k / (2.0 * p.inertia_h_s * tg_);
    sigma_ = 0.5 * (1.0 / tg_ + p.damping_pu / (2.0 * p.inertia_h_s));
    const double disc = sigma_ * sigma_ - wn2_;
    if (disc < -1e-9 * wn2_) {
      kind_ = Kind::kUnder;
      wd_ = std::sqrt(-disc);
      c_ = (sigma_ - wn2_ * tg_) / wd_;
      const double b = wn2_ * tg_, a = sigma_ * c_ + wd_;  // x' = e^{-st}(b cos + a sin)
      peak_s_ = (std::numbers::pi - std::atan2(b, a)) / wd_;
    } else if (disc > 1e-9 * wn2_) {
      kind_ = Kind::kOver;
      r1_ = -sigma_ + std::sqrt(disc);
      r2_ = -sigma_ - std::sqrt(disc);
      c1_ = wn2_ * (1.0 + r1_ * tg_) / (r1_ * (r1_ - r2_));
      c2_ = wn2_ * (1.0 + r2_ * tg_) / (r2_ * (r2_ - r1_));
      const double ratio = -c2_ * r2_ / (c1_ * r1_);  // x' = 0 where e^{(r1-r2)t} = ratio
      peak_s_ = ratio > 1.0 ? std::log(ratio) / (r1_ - r2_) : kNever;
    } else {
      kind_ = Kind::kCritical;
      kc_ = sigma_ - wn2_ * tg_;  // x = 1 - e^{-st}(1 + kc t)
      peak_s_ = kc_ < 0.0 ? -wn2_ * tg_ / (sigma_ * kc_) : kNever;
    }
  }

  // f(t) - f(0-) in Hz, t >= 0.
  double deviationHz(double t_s) const { return qss_hz_ * normalized(t_s); }
  // df/dt in Hz/s, t >= 0 (t = 0 gives the RoCoF_frequency value).
  double rocofHzPerS(double t_s) const { return qss_hz_ * normalizedRate(t_s); }
  double qssDeviationHz() const { return qss_hz_; }
  // First extremum of the response (the nadir for a load increase); infinity if the
  // response approaches its QSS value monotonically.
  double nadirTime_s() const { return peak_s_; }
  double nadirDeviationHz() const { return qss_hz_ * (1.0 + overshootGamma()); }
  // gamma of the paper's nad_frequency: nadir deviation = QSS deviation (1 + gamma).
  double overshootGamma() const {
    return std::isfinite(peak_s_) ? std::max(0.0, normalized(peak_s_) - 1.0) : 0.0;
  }
  double dampingRatio() const { return sigma_ / std::sqrt(wn2_); }

 private:
  enum class Kind { kUnder, kCritical, kOver };
  static constexpr double kNever = std::numeric_limits<double>::infinity();

  double normalized(double t) const {
    switch (kind_) {
      case Kind::kUnder:
        return 1.0 - std::exp(-sigma_ * t) * (std::cos(wd_ * t) + c_ * std::sin(wd_ * t));
      case Kind::kOver:
        return 1.0 + c1_ * std::exp(r1_ * t) + c2_ * std::exp(r2_ * t);
      case Kind::kCritical:
        return 1.0 - std::exp(-sigma_ * t) * (1.0 + kc_ * t);
    }
    return 0.0;
  }
  double normalizedRate(double t) const {
    switch (kind_) {
      case Kind::kUnder:
        return std::exp(-sigma_ * t) *
               (wn2_ * tg_ * std::cos(wd_ * t) + (sigma_ * c_ + wd_) * std::sin(wd_ * t));
      case Kind::kOver:
        return c1_ * r1_ * std::exp(r1_ * t) + c2_ * r2_ * std::exp(r2_ * t);
      case Kind::kCritical:
        return std::exp(-sigma_ * t) * (wn2_ * tg_ + sigma_ * kc_ * t);
    }
    return 0.0;
  }

  double tg_;
  double qss_hz_ = 0.0, wn2_ = 0.0, sigma_ = 0.0;
  Kind kind_ = Kind::kUnder;
  double wd_ = 0.0, c_ = 0.0;                         // under-damped
  double r1_ = 0.0, r2_ = 0.0, c1_ = 0.0, c2_ = 0.0;  // over-damped
  double kc_ = 0.0;                                   // critically damped
  double peak_s_ = kNever;
};

}  // namespace gei::dynamics
