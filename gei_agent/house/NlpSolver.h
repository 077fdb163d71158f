#pragma once
// Ipopt adapter: solves an NlpModel with exact derivatives (from NlpEval). Ipopt's types
// and exceptions stay in NlpSolver.cpp; the outcome is data (NlpStatus).
#include <memory>
#include <string>
#include <vector>

#include "gei_agent/house/NlpModel.h"

namespace gei::house {

enum class NlpStatus { kOptimal, kAcceptable, kInfeasible, kIterationLimit, kFailed };
const char* toString(NlpStatus s);

// A primal-dual point; used both as a result and as a warm start.
struct NlpPoint {
  std::vector<double> x, z_lo, z_hi, lambda;
  bool hasDuals() const { return !lambda.empty(); }
};

struct NlpResult {
  NlpStatus status = NlpStatus::kFailed;
  NlpPoint point;
  double objective = 0.0;
  int iterations = 0;
  double max_violation = 0.0;  // recomputed by us, not trusted from the solver
  std::string message;
};

struct NlpOptions {
  double tol = 1e-6;
  double constr_viol_tol = 1e-7;
  int max_iter = 300;
  double max_cpu_s = 2.0;
  int print_level = 0;  // Ipopt console output, for debugging only
  // "adaptive" solved lower-bound instances in 39-104 iterations where "monotone" took 400-700.
  std::string mu_strategy = "adaptive";
  std::string mu_oracle = "quality-function";  // "probing"/"loqo": no clear gain measured
};

class NlpSolver {
 public:
  explicit NlpSolver(NlpOptions opt = {});
  ~NlpSolver();
  NlpSolver(const NlpSolver&) = delete;
  NlpSolver& operator=(const NlpSolver&) = delete;
  // `start` must have x of the model's size; with duals it is a warm start.
  NlpResult solve(const NlpModel& model, const NlpPoint& start);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gei::house
