#pragma once
// Time-domain simulation of one island's VSG frequency dynamics over an interval (one
// 15-minute MPC step), driven by a schedule of load power steps.
//
// Island model. Inside an island all GFMs share ONE electrical frequency (infinitely
// stiff synchronizing coupling: feeder impedances between GFMs are small, and the
// inter-GFM oscillation modes they would add are fast and damped; the MPC's frequency
// model has no such modes either). State: the common dw = (f - f_nom) / f_nom and each
// GFM's droop-loop power P_m,i (kW). With S_i the rating and dw_i = dw - shift_i / f_nom
// (each GFM measures its deviation from its own, possibly shifted, reference):
//   (sum_i 2 H_i S_i) d(dw)/dt = sum_i (P_m,i - D_i S_i dw_i) - P_load(t)
//   T_g,i dP_m,i/dt           = p_set,i - k_f,i S_i dw_i - P_m,i
// and each GFM's output is its own swing equation, P_e,i = P_m,i - D_i S_i dw_i -
// 2 H_i S_i d(dw)/dt, so the outputs sum to the load. With one GFM this is exactly the
// model of VsgParams.h. P_load is the island's net demand seen by the GFMs (loads minus
// GFL PV), taken as constant power (no frequency dependence). An island joined to the TG
// runs at f_nom: dw is held at 0, the GFMs follow their droop loops and the TG supplies
// the rest.
//
// Integration: classical RK4 at a fixed step dt <= 10 ms (shortened so that it divides
// the interval). A load step at t takes effect at the first grid instant >= t.
#include <string>
#include <vector>

#include "common/dynamics/VsgParams.h"

namespace gei::dynamics {

// The island's net demand becomes load_kw at t_s (seconds from the interval start).
struct LoadStep {
  double t_s = 0.0;
  double load_kw = 0.0;
};

struct IslandState {
  double f_hz = kNominalFrequencyHz;  // the island's common frequency
  std::vector<double> p_m_kw;         // per GFM, droop-loop power, same order as the GFMs
};

struct IslandSimOptions {
  double duration_s = 900.0;
  double dt_s = 0.005;          // <= 0.01
  double rocof_window_s = 0.1;  // window of the relay-style (averaged) RoCoF
  double trace_every_s = 0.0;   // > 0: record a trace point this often
  double f_nom_hz = kNominalFrequencyHz;
  bool tg_connected = false;  // island joined to the TG: frequency fixed at f_nom
};

enum class SimStatus { kOk, kDiverged };

struct GfmSummary {
  std::string name;
  double p_start_kw = 0.0;  // output right after the t = 0 load step
  double p_end_kw = 0.0;
  double p_min_kw = 0.0;
  double p_max_kw = 0.0;
  double energy_kwh = 0.0;  // delivered over the interval (> 0 discharging)
};

struct TracePoint {
  double t_s = 0.0;
  double f_hz = 0.0;
  double rocof_hz_s = 0.0;
  double phase_deg = 0.0;  // 360 * integral of (f - f_nom) dt from the start
  std::vector<double> p_e_kw;
};

struct IslandSimResult {
  SimStatus status = SimStatus::kOk;
  std::string message;  // why, when not kOk
  // Frequency summary; every GFM of the island sees this same frequency.
  double f_start_hz = 0.0;                 // at t = 0, before any step
  double f_min_hz = 0.0, t_f_min_s = 0.0;  // nadir
  double f_max_hz = 0.0, t_f_max_s = 0.0;  // zenith (load decreases)
  double f_end_hz = 0.0;                   // at the end of the interval (QSS)
  // Instantaneous df/dt (from the model, as the MPC's RoCoF_frequency predicts): the
  // signed value of largest magnitude over the interval, sampled at every grid instant
  // (after a load step takes effect, so a step's t = 0+ value is included).
  double rocof_max_hz_s = 0.0;
  // Relay-style RoCoF: signed largest (f(t) - f(t - W)) / W over windows W =
  // rocof_window_s lying inside the interval. Smaller than the instantaneous value.
  double rocof_window_hz_s = 0.0;
  // 360 * integral of (f - f_nom) dt: how far this island's voltage phase advanced
  // against a 60 Hz reference (for the SSW synchronizer's angle difference).
  double phase_advance_deg = 0.0;
  std::vector<GfmSummary> gfms;
  double tg_p_end_kw = 0.0;  // TG output at the end (tg_connected only)
  double tg_energy_kwh = 0.0;
  IslandState final_state;  // the next interval's initial state
  std::vector<TracePoint> trace;
};

// Equilibrium of the island with a constant load (all GFMs at their droop QSS).
IslandState steadyState(const std::vector<GfmUnit>& gfms, double load_kw,
                        const IslandSimOptions& options);

// The state right after two islands merge through an SSW: the common frequency is the
// inertia-weighted mean (kinetic energy of the virtual rotors is conserved to first
// order); the GFMs keep their droop-loop powers. The merged GFM list is a then b.
IslandState mergeStates(const std::vector<GfmUnit>& gfms_a, const IslandState& a,
                        const std::vector<GfmUnit>& gfms_b, const IslandState& b);

// Simulate [0, duration_s]. `schedule` must start at t_s = 0 and be sorted by time.
// Throws InputError on bad options, parameters or schedule; a numerical blow-up is
// reported as SimStatus::kDiverged.
IslandSimResult simulateIsland(const std::vector<GfmUnit>& gfms, const IslandState& initial,
                               const std::vector<LoadStep>& schedule,
                               const IslandSimOptions& options);

}  // namespace gei::dynamics
