#include "utility_controller/milp/BlackStartPlanner.h"

#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/StartHeuristics.h"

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
  // Candidate MIP starts, each checked by its fixed-integer LP; the best one
  // goes to CBC, so that a time limit always leaves an incumbent.
  std::vector<std::pair<const char*, MipStart>> candidates;
  if (previous != nullptr) candidates.emplace_back("shifted previous plan", shiftedStart(in, model, *previous));
  candidates.emplace_back("greedy energization", greedyStart(in, model));
  candidates.emplace_back("hold present state", holdStart(in, model));
  MipStart start;
  double best = -kInf;
  std::string chosen = "none feasible";
  for (auto& [name, cand] : candidates) {
    double obj = 0.0;
    if (evaluateStart(model.milp, cand, obj) && obj > best + 1e-9) {
      best = obj;
      start = std::move(cand);
      chosen = name;
    }
  }
  r.log.push_back("milp start: " + chosen + (start.empty() ? "" : ", objective " + std::to_string(best)));
  r.outcome = solveWithCbc(model.milp, solveOptionsFrom(in.options), start);
  r.log.insert(r.log.begin(), describe(r.outcome));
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
