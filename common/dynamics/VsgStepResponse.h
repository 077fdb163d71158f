#pragma once
// The response of one VSG (VsgParams.h) to a step dP of its electrical load at t = 0 from
// equilibrium, in the paper's terms: its QSS deviation, nadir and overshoot factor gamma.
// With x = dw / dw_qss the model gives
//   X(s) = wn^2 (1 + s T_g) / (s (s^2 + 2 sigma s + wn^2)),
//   wn^2 = (D + k_f) / (2 H T_g),   2 sigma = 1 / T_g + D / (2 H),
// a second-order system with a zero at -1/T_g; the zero is why the nadir overshoots the
// QSS deviation even when the poles are well damped. The load step alone of VsgResponse.h
// (which adds a shift of the reference). Header-only so that the MPC can use it (through
// VsgAlgebra.h) without linking the simulator.
#include <algorithm>
#include <cmath>

#include "common/dynamics/VsgParams.h"
#include "common/dynamics/VsgResponse.h"

namespace gei::dynamics {

class VsgStepResponse {
 public:
  // dp_kw > 0 is a load increase (frequency falls).
  VsgStepResponse(const VsgParams& p, double dp_kw, double f_nom_hz = kNominalFrequencyHz)
      : r_(p, dp_kw, 0.0, f_nom_hz) {}

  // f(t) - f(0-) in Hz, t >= 0.
  double deviationHz(double t_s) const { return r_.deviationHz(t_s); }
  // df/dt in Hz/s, t >= 0 (t = 0 gives the RoCoF_frequency value).
  double rocofHzPerS(double t_s) const { return r_.rateHzPerS(t_s); }
  double qssDeviationHz() const { return r_.qssDeviationHz(); }
  // First extremum of the response (the nadir for a load increase); infinity if the
  // response approaches its QSS value monotonically.
  double nadirTime_s() const { return r_.firstExtremumTime_s(); }
  double nadirDeviationHz() const { return qssDeviationHz() * (1.0 + overshootGamma()); }
  // gamma of the paper's nad_frequency: nadir deviation = QSS deviation (1 + gamma).
  double overshootGamma() const {
    const double t = nadirTime_s(), qss = qssDeviationHz();
    return std::isfinite(t) && qss != 0.0 ? std::max(0.0, deviationHz(t) / qss - 1.0) : 0.0;
  }
  double dampingRatio() const { return r_.dampingRatio(); }

 private:
  VsgResponse r_;
};

}  // namespace gei::dynamics
