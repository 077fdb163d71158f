#include "utility_controller/milp/BlackStartPlanner.h"

#include "utility_controller/milp/BlackStartModel.h"

namespace gei::milp {

SolveOptions solveOptionsFrom(const Options& o) {
  SolveOptions s;
  s.time_limit_s = o.time_limit_s;
  s.rel_gap = o.rel_gap;
  s.threads = o.threads;
  return s;
}

StepResult planStep(const BlackStartInput& in, const BlackStartPlan* previous) {
  StepResult r;
  const BlackStartModel model = buildBlackStartModel(in);
  std::vector<std::pair<int, double>> start;
  if (previous != nullptr) start = shiftedStart(in, model, *previous);
  r.outcome = solveWithCbc(model.milp, solveOptionsFrom(in.options), start);
  r.log.push_back(describe(r.outcome));
  if (r.outcome.hasSolution()) {
    r.plan = extractPlan(in, model, r.outcome);
  } else {
    r.plan = fallbackPlan(in, toString(r.outcome.status));
    r.log.push_back("milp: no usable solution (" + std::string(toString(r.outcome.status)) +
                    "); applying the safe fallback plan");
  }
  return r;
}

}  // namespace gei::milp
