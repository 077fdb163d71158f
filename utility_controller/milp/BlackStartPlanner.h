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
// the TG's synchronizing switch enumerated (switches never open, so every plan closes it
// at one interval or never), the largest of those LPs. The plain LP relaxation closes that
// switch fractionally and so escapes the TG's fixed voltage. Without a TG, or with its
// switch already closed, it is the plain LP relaxation bound. +inf when no LP is feasible.
double tgSwitchBound(const BlackStartInput& in, const BlackStartModel& model);

}  // namespace gei::milp
