#pragma once
// One receding-horizon step: build the model from the snapshot, solve it with
// CBC (warm-started from the previous plan when given), check it, and return the
// plan, or the safe fallback plan when no solution exists.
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

// A valid upper bound for the full model: its LP relaxation with the closing interval of
// every open synchronizing switch enumerated (switches never open, so every plan closes
// each at one interval or never), the largest LP over those assignments, found depth
// first with each partial assignment's LP pruning its subtree. The plain LP relaxation
// closes SSWs a little (1-10 %) and so escapes the TG's fixed voltage and lets power
// cross between unsynchronized islands. Without an open SSW it is the plain LP relaxation
// bound. +inf when an LP fails, when more than `max_lps` would be needed, or as soon as
// the bound is known to exceed `give_up_above` (a bound the caller has already); -inf
// when no assignment is feasible. `probe` (a point of the model, or empty): its closing
// intervals are tried first, so that a hopeless enumeration stops after one LP.
double syncSwitchBound(const BlackStartInput& in, const BlackStartModel& model, double give_up_above = kInf,
                       const std::vector<double>& probe = {}, int max_lps = 400);

}  // namespace gei::milp
