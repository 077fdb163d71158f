#pragma once
// The stated bound on how far an island's realized output may be from the planned one
// (kW), shared by the MPC's rows, its plan check and the greedy baseline. Measured causes
// (launch_scripts/step_mismatch.py, docs/frequency.md): the passive houses' forecast
// errors, which nothing on the feeder can remove, and a small rest whatever is served (AC
// losses the lossless model leaves out, GEI houses whose battery is at a limit and cannot
// hold the meter at the dispatch).
#include <algorithm>
#include <cmath>

#include "common/scenario/Scenario.h"

namespace gei::mpc {

// base_kw, plus `sigmas` standard deviations of the passive houses' summed forecast
// errors, independent and uniform within +-passive_error_frac of each one's forecast:
// sigma = frac / sqrt(3) * sqrt(sum of forecast^2).
struct MismatchSpec {
  double base_kw = 0.0;
  double passive_error_frac = 0.0;
  double sigmas = 3.0;
};

// A GFM's weight in sharing its island's mismatch: its settled response, S (D + k_f).
inline double droopWeight(double s_rated_kva, double damping_pu, double droop_pu) {
  return s_rated_kva * (damping_pu + droop_pu);
}

inline MismatchSpec mismatchOf(const scenario::MpcSpec& m) {
  return {m.mismatch_base_kw, m.passive_error_frac, m.mismatch_sigmas};
}

inline double statedMismatchKw(const MismatchSpec& m, double passive_forecast_sq_sum_kw2) {
  return m.base_kw +
         m.sigmas * m.passive_error_frac / std::sqrt(3.0) * std::sqrt(std::max(0.0, passive_forecast_sq_sum_kw2));
}

}  // namespace gei::mpc
