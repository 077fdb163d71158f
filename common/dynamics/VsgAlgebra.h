#pragma once
// The MPC's algebraic frequency predictions for a VSG (paper, Section IV), in the
// semantics both grid_sim and the MILP use. Powers in kW, ratings in kVA, so the
// paper's per-unit ratio dP / S appears explicitly. Signs: dp_kw > 0 is a load
// increase and gives a negative frequency deviation and a negative RoCoF; the paper's
// bounds are two-sided, so a caller may bound either sign.
// Header-only: include it from the MILP without linking grid_sim.
#include <vector>

#include "common/dynamics/VsgParams.h"
#include "common/dynamics/VsgStepResponse.h"

namespace gei::dynamics {

// Drop_frequency: dF_qss = -f* dP / (S (D + k_f)), Hz.
inline double qssDeviationHz(double dp_kw, const VsgParams& p,
                             double f_nom_hz = kNominalFrequencyHz) {
  return -f_nom_hz * dp_kw / (p.s_rated_kva * (p.damping_pu + p.droop_pu));
}

// RoCoF_frequency at t = 0+: f* dP / (2 H S), Hz/s (the paper's form omits f*, giving
// pu/s; we use Hz/s).
inline double rocofHzPerS(double dp_kw, const VsgParams& p, double f_nom_hz = kNominalFrequencyHz) {
  return -f_nom_hz * dp_kw / (2.0 * p.inertia_h_s * p.s_rated_kva);
}

// gamma of nad_frequency: the nadir overshoot of the model's step response beyond its
// QSS deviation, from H, D, k_f, T_g (VsgStepResponse.h derives it). Independent of dP.
inline double nadirFactorGamma(const VsgParams& p) {
  return VsgStepResponse(p, 1.0).overshootGamma();
}

// nad_frequency: dF_nad = dF_qss (1 + gamma), Hz, relative to the frequency before the step.
inline double nadirDeviationHz(double dp_kw, const VsgParams& p,
                               double f_nom_hz = kNominalFrequencyHz) {
  return qssDeviationHz(dp_kw, p, f_nom_hz) * (1.0 + nadirFactorGamma(p));
}

// synchronization: f = f* (1 - (P - p_set) / (S (D + k_f))) + shift, Hz, for one GFM
// alone in its island delivering p_kw (the paper's form has p_set = 0).
inline double qssFrequencyHz(double p_kw, const VsgParams& p, double f_shift_hz = 0.0,
                             double p_set_kw = 0.0, double f_nom_hz = kNominalFrequencyHz) {
  return f_nom_hz * (1.0 - (p_kw - p_set_kw) / (p.s_rated_kva * (p.damping_pu + p.droop_pu))) +
         f_shift_hz;
}

// QSS of a merged island: one frequency, GFMs sharing the load by their droops
// S_i (D_i + k_fi). Returns the frequency; fills p_kw[i] with each GFM's output.
// Sum of outputs = load_kw.
inline double mergedQssFrequencyHz(const std::vector<GfmUnit>& gfms, double load_kw,
                                   std::vector<double>* p_kw = nullptr,
                                   double f_nom_hz = kNominalFrequencyHz) {
  double stiffness_kw = 0.0, free_kw = 0.0;  // sum S K, sum (p_set + S K shift / f*)
  for (const auto& g : gfms) {
    const double sk = g.params.s_rated_kva * (g.params.damping_pu + g.params.droop_pu);
    stiffness_kw += sk;
    free_kw += g.p_set_kw + sk * g.f_shift_hz / f_nom_hz;
  }
  const double dw = (free_kw - load_kw) / stiffness_kw;  // (f - f*) / f*
  if (p_kw != nullptr) {
    p_kw->clear();
    for (const auto& g : gfms) {
      const double sk = g.params.s_rated_kva * (g.params.damping_pu + g.params.droop_pu);
      p_kw->push_back(g.p_set_kw - sk * (dw - g.f_shift_hz / f_nom_hz));
    }
  }
  return f_nom_hz * (1.0 + dw);
}

// One VSG equivalent to a merged island's GFMs (sharing one frequency): ratings add, H,
// D and k_f are rating-weighted means. Exact (the island then IS this second-order
// model, so VsgStepResponse predicts it) when all GFMs have the same T_g; otherwise T_g
// is the rating-weighted mean and `exact` is false.
struct EquivalentVsg {
  VsgParams params;
  bool exact = true;
};
inline EquivalentVsg equivalentVsg(const std::vector<GfmUnit>& gfms) {
  EquivalentVsg e;
  double s = 0.0, h = 0.0, d = 0.0, k = 0.0, tg = 0.0;
  for (const auto& g : gfms) {
    const auto& p = g.params;
    s += p.s_rated_kva;
    h += p.s_rated_kva * p.inertia_h_s;
    d += p.s_rated_kva * p.damping_pu;
    k += p.s_rated_kva * p.droop_pu;
    tg += p.s_rated_kva * p.governor_tau_s;
    if (p.governor_tau_s != gfms.front().params.governor_tau_s) e.exact = false;
  }
  if (s > 0.0) e.params = VsgParams{s, h / s, d / s, k / s, tg / s};
  return e;
}

}  // namespace gei::dynamics
