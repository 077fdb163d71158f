#pragma once
// Parameters of one GFM-BESS under virtual-synchronous-generator (VSG) control, in
// per unit of the inverter's rated apparent power S. One model, used by grid_sim's
// time-domain simulation and by the MPC's algebraic frequency constraints alike.
//
// The model (per unit, dw = (f - f_ref) / f_nom, p = P / S):
//   swing:        2 H  d(dw)/dt = p_m - p_e - D dw
//   droop loop:   T_g  d(p_m)/dt = p_set - k_f dw - p_m
// D is the VSG's damping, k_f its frequency droop gain (1 / droop; k_f = 40 is a 2.5 %
// droop), T_g the lag of its active-power loop (the "governor" a VSG emulates). In
// steady state dw = (p_set - p_e) / (D + k_f): both D and k_f act as droop in an island.
//
// Defaults, for a ~25 kVA battery inverter; the paper gives none (DESIGN.md says to
// choose), so these are typical of the VSG literature for small inverters:
//   H = 5 s        virtual inertia; VSG studies use 2-10 s (a battery can emulate
//                  more than a rotating set of this size would have);
//   D = 20 pu      damping, i.e. 5 % of rated power per 0.25 % frequency deviation;
//   k_f = 40 pu    2.5 % droop, within the 1-5 % of IEEE 1547 / typical GFM settings;
//   T_g = 0.5 s    active-power loop lag, typical 0.1-1 s low-pass in VSG control.
// With these, damping ratio 0.58, a rated-power step gives 1 Hz QSS deviation, RoCoF
// 6 Hz/s and nadir factor gamma 0.47.
#include <cmath>
#include <string>

#include "common/core/Error.h"

namespace gei::dynamics {

inline constexpr double kNominalFrequencyHz = 60.0;

struct VsgParams {
  double rating_kva = 24.5;      // S, rated apparent power (all three phases)
  double inertia_h_s = 5.0;      // H
  double damping_pu = 20.0;      // D
  double droop_kf_pu = 40.0;     // k_f
  double power_loop_tg_s = 0.5;  // T_g
};

// Throws InputError naming `what` (e.g. "scenario.yaml: gfm BESS1") and the bad field.
inline void validate(const VsgParams& p, const std::string& what) {
  auto need = [&](bool ok, const char* field, const char* expected, double got) {
    if (!ok || !std::isfinite(got)) {
      throw InputError(what + ": field '" + field + "' must be " + expected + ", got " +
                       std::to_string(got));
    }
  };
  need(p.rating_kva > 0.0, "rating_kva", "> 0", p.rating_kva);
  need(p.inertia_h_s > 0.0, "inertia_h_s", "> 0", p.inertia_h_s);
  need(p.damping_pu >= 0.0, "damping_pu", ">= 0", p.damping_pu);
  need(p.droop_kf_pu >= 0.0, "droop_kf_pu", ">= 0", p.droop_kf_pu);
  need(p.damping_pu + p.droop_kf_pu > 0.0, "damping_pu + droop_kf_pu", "> 0",
       p.damping_pu + p.droop_kf_pu);
  need(p.power_loop_tg_s > 0.0, "power_loop_tg_s", "> 0", p.power_loop_tg_s);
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
