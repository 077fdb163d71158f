#pragma once
// The stated bound on how far an island's realized output may be from the planned one
// (kW), shared by the MPC's rows, its plan check and the greedy baseline. Measured causes
// (launch_scripts/step_mismatch.py, docs/frequency.md): the passive houses' forecast
// errors, which nothing on the feeder can remove; GEI houses whose battery is at a limit
// and cannot hold the meter at the dispatch; a small rest whatever is served (AC losses
// the lossless model leaves out).
#include <algorithm>
#include <cmath>

#include "common/scenario/Scenario.h"

namespace gei::mpc {

// base_kw, plus `sigmas` standard deviations of the island's houses' summed errors, each
// independent of the others: a passive house's uniform within +-passive_error_frac of its
// forecast (variance frac^2 forecast^2 / 3), a GEI house's of standard deviation
// gei_residual_kw.
struct MismatchSpec {
  double base_kw = 0.0;
  double passive_error_frac = 0.0;
  double gei_residual_kw = 0.0;
  double sigmas = 3.0;
};

// What an island serves, as the stated mismatch needs it.
struct IslandHouses {
  double passive_forecast_sq_sum_kw2 = 0.0;  // sum of the passive houses' forecasts squared
  int gei_houses = 0;
};

// A GFM's weight in sharing its island's mismatch: its settled response, S (D + k_f).
inline double droopWeight(double s_rated_kva, double damping_pu, double droop_pu) {
  return s_rated_kva * (damping_pu + droop_pu);
}

inline MismatchSpec mismatchOf(const scenario::MpcSpec& m) {
  return {m.mismatch_base_kw, m.passive_error_frac, m.gei_residual_kw, m.mismatch_sigmas};
}

inline double statedMismatchKw(const MismatchSpec& m, const IslandHouses& h) {
  const double variance = m.passive_error_frac * m.passive_error_frac / 3.0 * std::max(0.0, h.passive_forecast_sq_sum_kw2) +
                          std::max(0, h.gei_houses) * m.gei_residual_kw * m.gei_residual_kw;
  return m.base_kw + m.sigmas * std::sqrt(variance);
}

}  // namespace gei::mpc
