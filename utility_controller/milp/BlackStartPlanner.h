#pragma once
// One receding-horizon step: build the model from the snapshot, solve it with
// CBC (warm-started from the previous plan when given), check it, and return the
// plan, or the safe fallback plan when no solution exists.
#include <functional>
#include <string>
#include <vector>

#include "utility_controller/milp/BlackStartInput.h"
#include "utility_controller/milp/BlackStartPlan.h"
#include "utility_controller/milp/CbcAdapter.h"

namespace gei::milp {

struct StepResult {
  BlackStartPlan plan;
  SolveOutcome outcome;
  std::vector<std::string> log;  // lines for the caller's logger
};

// Throws gei::InputError when the input is inconsistent; solver trouble never
// throws (it yields the fallback plan, logged as such).
StepResult planStep(const BlackStartInput& in, const BlackStartPlan* previous = nullptr);

SolveOptions solveOptionsFrom(const Options& o);

// A valid upper bound for the full model: the largest LP relaxation over a branch and
// bound on the switching alone. Each node confines an open switch's closing to a range of
// intervals (switches never open within a plan); best first, so that the largest LP left
// open is a valid bound whenever it stops; it ends when that node has every switch whole
// (its LP bounds every switching left) or is at or below the floor. The plain LP relaxation
// closes switches a little (1-25 %) and so escapes the voltage limits, the TG's fixed
// voltage, the islands' synchronization and the frequency limits of a block's pickup: on
// IEEE 123 at 09:30 it was 2.0 % above the optimum, and with every switch whole its LP is
// within 0.002 % of it.
struct SwitchingBoundOptions {
  // The bound is never below this (e.g. a known plan's objective plus the accuracy wanted):
  // no node whose LP is at or below it is explored.
  double floor = -kInf;
  // Give up (+inf) once the bound is known to exceed this (a bound the caller already has).
  double give_up_above = kInf;
  // Out of LPs or time, the bound is the largest LP left open (and `stopped` says why).
  int max_lps = 400;
  double time_limit_s = kInf;
  int threads = 1;  // 2: a node's children are solved side by side on two LPs
  std::function<void(const std::string&)> trace;  // one line per node, when set
};
struct SwitchingBound {
  // +inf when an LP failed or it gave up; otherwise max(floor, the largest LP left open
  // when it stopped): -inf when no switching is feasible and no floor was given.
  double bound = kInf;
  int lps = 0, leaves = 0;
  double seconds = 0;
  std::string stopped;  // why it stopped before the end (the bound is then looser), or empty
};
SwitchingBound switchingBound(const BlackStartInput& in, const BlackStartModel& model,
                              const SwitchingBoundOptions& options = {});

}  // namespace gei::milp
