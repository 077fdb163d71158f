#pragma once
// Switch interlocks: may a switch close, given the state of its two sides? Pure logic:
// the caller (grid_sim's topology) says what each side is; nothing here knows the feeder.
//
// ESW (energizing switch, paper eqs. ESW_1/ESW_2): closes when at most one side is live;
// tying two live sides needs a synchronism check, which an ESW does not have.
// SSW (synchronizing switch, eqs. SSW_0..SSW_F): with one side dead it closes as a plain
// energizing close (SSW_0 allows it). With both sides live it acts like a real
// synchronizer: frequency and voltage-magnitude differences must be within the limits;
// the two sides' phase angles slip at 360 (f_a - f_b) deg/s, and the breaker closes at the
// first instant inside the window at which |angle difference| <= the angle limit. If that
// instant does not come within the window, the switch stays open. The slip is taken as
// constant over the window (the islands are at their QSS frequencies when it starts).
#include <string>
#include <vector>

#include "grid_sim/interlocks/InterlockDecision.h"

namespace gei::interlocks {

// One side of a switch when the command is applied.
struct SideState {
  std::string name;  // for messages, e.g. the block "B1" or "TG"
  bool energized = false;
  double f_hz = 60.0;      // live sides only
  double v_pu = 1.0;       // voltage magnitude at the switch terminal (reference phase)
  double angle_deg = 0.0;  // voltage angle at the switch terminal, same reference for both
};

// IEEE 1547-2018 Table 5 for DER up to 500 kVA; field names as the scenario's
// `synchronism:` section.
struct SyncLimits {
  double frequency_hz = 0.3;
  double voltage_pct = 10.0;  // of nominal: |V_a - V_b| <= 0.10 pu
  double angle_deg = 20.0;
  // Auto-synchronizer speed bias (0 = off, the plain sync check). When > 0 and the
  // sides slip slower than this, the synchronizer (like a commercial auto-synchronizer
  // biasing the incoming unit's speed) makes side a slip at this rate in the direction
  // that reaches the angle window sooner; the decision's slip_bias_hz says by how much
  // side a's frequency must move. Must be below frequency_hz.
  double assist_slip_hz = 0.0;
};

InterlockDecision checkEswClose(const std::string& switch_name, const SideState& a,
                                const SideState& b);

// The synchronizer under a constant slip. It closes once the angle difference is inside
// the window and no longer comes nearer to zero: at the zero crossing when the slip
// carries it there (at the window's end at the latest), at once when it does not.
// window_s: how long the synchronizer may wait (the step, e.g. 900 s).
InterlockDecision checkSswClose(const std::string& switch_name, const SideState& a,
                                const SideState& b, const SyncLimits& limits, double window_s);

// One live side's frequency and terminal voltage angle over the window, as simulated.
struct SideTrajectory {
  std::vector<double> t_s, f_hz, angle_deg;
};

// The synchronizer on simulated sides (both live; the instants t_s the same on both, in
// order): from the first sample at which the frequency and angle differences are within
// the limits, it waits while the angle still comes nearer to zero and closes at the first
// closest approach (a synchronizer aims at phase coincidence; the window only permits; a
// close at the window's edge swings the islands' powers by the whole window angle). The
// voltage magnitudes, a and b's v_pu, are taken as constant over the window. Refused when
// no sample is within the limits, with the closest approach in the reason.
// limits.assist_slip_hz is not applied here: a speed bias changes the trajectories.
InterlockDecision checkSswCloseOver(const std::string& switch_name, const SideState& a, const SideState& b,
                                    const SideTrajectory& ta, const SideTrajectory& tb, const SyncLimits& limits);

// The angle a wrapped to (-180, 180].
double wrapAngleDeg(double a);

}  // namespace gei::interlocks
