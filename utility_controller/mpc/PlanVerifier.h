#pragma once
// A plan's first interval simulated before it is sent: the islands it makes (its switch
// closures merge islands), each island's GFMs with the plan's shifts, their planned load
// step, through the same VSG simulation grid_sim integrates (common/dynamics). The MILP's
// frequency rows are per GFM and linear; the simulation is the island as a whole (GFMs
// sharing one frequency, a merge's inertia-weighted start), so this is what catches what
// the rows do not see. Plain C++ (no DDS), tested in tests/utility_controller/mpc.
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "utility_controller/milp/BlackStartInput.h"
#include "utility_controller/milp/BlackStartPlan.h"
#include "utility_controller/milp/BlackStartPlanner.h"
#include "utility_controller/mpc/StepMismatch.h"

namespace gei::mpc {

// The limits the simulated interval must hold (the scenario's, not the MILP's tightened
// ones), each less `tolerance` of its size (a band's half-width for the band).
struct VerifyLimits {
  double frequency_min_hz = 59.5, frequency_max_hz = 60.5;
  double qss_max_deviation_hz = 0.5;
  double nadir_max_deviation_hz = 0.5;
  double rocof_hz_per_s = 2.0;
  double tolerance = 0.02;
  // The realized load step may differ from the planned one by the stated mismatch of the
  // island's passive houses served in interval 1: both ends are simulated.
  MismatchSpec mismatch;
  double sim_dt_s = 0.005;  // as grid_sim (PhysicsOptions::sim_dt_s)
};

struct GfmVerdict {
  std::string name;
  int island = -1;  // index into the interval's islands; -1: TG-tied or dead (not checked)
  double f_start_hz = 0, f_min_hz = 0, f_max_hz = 0, f_end_hz = 0, rocof_hz_s = 0;
  double step_kw = 0, shift_step_hz = 0;
  double mismatch_kw = 0;  // its share (by droop) of its island's stated mismatch
  // Its island's step alone, before a synchronizing close in interval 1 (NaN: no such close).
  double step_before_merge_kw = std::numeric_limits<double>::quiet_NaN();
  double mismatch_before_merge_kw = 0;  // that island's stated mismatch
  // The largest ratio of a simulated excursion to what its limit allows (<= 1 passes);
  // `worst` names that limit.
  double ratio = 0;
  std::string worst;
};

struct PlanVerdict {
  bool ok = true;
  std::vector<GfmVerdict> gfms;
  std::string describe() const;  // one line: the failing GFMs and why, or "ok"
};

PlanVerdict verifyFirstInterval(const milp::BlackStartInput& in, const milp::BlackStartPlan& plan,
                                const VerifyLimits& limits);

// One MPC step with its check: solve, simulate the first interval, and while it fails,
// cut (scale the failing GFMs' first-interval excursions, Gfm::first_step_scale, by what
// the simulation exceeded) and solve again without the switching bound (it only
// reports), within time_limit_s from the start. A plan that never passes is replaced by
// the fallback plan (switches held, no new pickups).
struct RepairOptions {
  double time_limit_s = 45.0;
  // The first solve's share of time_limit_s: the rest is kept for repairs. (With all of it,
  // a first solve that ran to the limit left time for one repair, and a plan that needed
  // two went out as the fallback.)
  double first_solve_share = 0.7;
  int max_repairs = 6;
  double min_repair_s = 2.0;  // no repair is started with less time left
};
struct VerifiedStep {
  milp::StepResult result;  // what is sent
  PlanVerdict verdict;      // of the last plan checked
  int repairs = 0;
  double seconds = 0;
};
VerifiedStep planVerified(milp::BlackStartInput in, const milp::BlackStartPlan* previous, const VerifyLimits& limits,
                          const RepairOptions& options,
                          const std::function<void(bool warn, const std::string& line)>& log);

}  // namespace gei::mpc
