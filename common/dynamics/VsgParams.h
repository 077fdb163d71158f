#pragma once
// Parameters of one GFM-BESS under virtual-synchronous-generator (VSG) control, in
// per unit of the inverter's rated apparent power S. One model, used by grid_sim's
// time-domain simulation and by the MPC's algebraic frequency constraints alike.
//
// The model (per unit, dw = (f - f_ref) / f_nom, p = P / S):
//   swing:        2 H  d(dw)/dt = p_m - p_e - D dw
//   droop loop:   T_g  d(p_m)/dt = p_set - k_f dw - p_m
// D is the VSG's damping, k_f (droop_pu) its frequency droop gain (1 / droop; k_f = 100
// is a 1 % droop), T_g (governor_tau_s) the lag of its active-power loop (the "governor"
// a VSG emulates). In steady state dw = (p_set - p_e) / (D + k_f): in an island both D
// and k_f act as droop. Field names follow the scenario file's `gfms:` entries.
//
// Defaults = the default scenario's (data/scenarios/ieee123_blackstart.yaml); the paper
// gives none, these are typical of the VSG literature for small inverters:
//   H = 5 s        virtual inertia; VSG studies use 2-10 s;
//   D = 20 pu      damping, 5 % of rated power per 0.25 % frequency deviation;
//   k_f = 100 pu   1 % droop; D + k_f = 120 puts rated output at -0.5 Hz;
//   T_g = 0.5 s    active-power loop lag, a typical 0.1-1 s low-pass in VSG control.
// With these: damping ratio 0.41, and a rated-power step gives 0.5 Hz QSS deviation,
// 6 Hz/s RoCoF and nadir factor gamma 1.108 (nadir 1.05 Hz, at 0.35 s).
#include <cmath>
#include <string>

#include "common/core/Error.h"

namespace gei::dynamics {

inline constexpr double kNominalFrequencyHz = 60.0;

struct VsgParams {
  double s_rated_kva = 24.5;    // S, rated apparent power (all three phases)
  double inertia_h_s = 5.0;     // H
  double damping_pu = 20.0;     // D
  double droop_pu = 100.0;      // k_f
  double governor_tau_s = 0.5;  // T_g
};

// Throws InputError naming `what` (e.g. "scenario.yaml: gfm BESS1") and the bad field.
inline void validate(const VsgParams& p, const std::string& what) {
  auto need = [&](bool ok, const char* field, const char* expected, double got) {
    if (!ok || !std::isfinite(got)) {
      throw InputError(what + ": field '" + field + "' must be " + expected + ", got " +
                       std::to_string(got));
    }
  };
  need(p.s_rated_kva > 0.0, "s_rated_kva", "> 0", p.s_rated_kva);
  need(p.inertia_h_s > 0.0, "inertia_h_s", "> 0", p.inertia_h_s);
  need(p.damping_pu >= 0.0, "damping_pu", ">= 0", p.damping_pu);
  need(p.droop_pu >= 0.0, "droop_pu", ">= 0", p.droop_pu);
  need(p.damping_pu + p.droop_pu > 0.0, "damping_pu + droop_pu", "> 0", p.damping_pu + p.droop_pu);
  need(p.governor_tau_s > 0.0, "governor_tau_s", "> 0", p.governor_tau_s);
}

// One GFM as the island dynamics see it: its VSG parameters and the set points of the
// step. p_set_kw is the output at which it runs at f_ref = f_nom + f_shift_hz (the paper's
// synchronization equation has p_set = 0); f_shift_hz is the paper's frequency
// reference shift (Delta f*).
struct GfmUnit {
  std::string name;
  VsgParams params;
  double p_set_kw = 0.0;
  double f_shift_hz = 0.0;
};

}  // namespace gei::dynamics
