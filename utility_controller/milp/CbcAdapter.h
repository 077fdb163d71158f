#pragma once
// The only place that sees CBC: solves a MilpModel and returns the outcome as
// data. CBC/COIN exceptions are caught here. Every returned point is polished
// (integers rounded; fixed-integer LP re-solved if needed) and checked against the model's own
// rows; a wrong one, or an "infeasible" from preprocessing, triggers a re-solve
// without preprocessing.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "utility_controller/milp/MilpModel.h"

namespace gei::milp {

enum class SolveStatus {
  Optimal,         // within the relative gap
  TimeLimit,       // stopped at the time limit with an incumbent
  Feasible,        // a checked solution whose gap is above the target (two-stage solve)
  Infeasible,      // proven infeasible (confirmed without preprocessing)
  NoSolution,      // stopped without any incumbent
  Error            // adapter or solver failure (message says what)
};
const char* toString(SolveStatus s);

struct SolveOptions {
  double time_limit_s = 45.0;
  double rel_gap = 0.005;
  int threads = 2;
  bool deterministic = true;  // CBC's deterministic parallel mode (threads + 100)
  bool preprocess = true;
  double feasibility_tol = 1e-5;  // max row/bound violation accepted after polishing
  int log_level = 0;              // CBC's own log on stdout (0 = quiet)
};

struct SolveOutcome {
  SolveStatus status = SolveStatus::Error;
  std::vector<double> x;  // column values (empty when no solution)
  double objective = 0.0;
  double best_bound = 0.0;
  double gap = 0.0;  // relative
  long nodes = 0;
  double time_s = 0.0;
  int rows = 0, columns = 0, integers = 0;
  double max_violation = 0.0;
  std::string worst_row;
  bool resolved_without_preprocessing = false;
  bool used_start = false;
  std::string message;
  bool hasSolution() const {
    return status == SolveStatus::Optimal || status == SolveStatus::TimeLimit || status == SolveStatus::Feasible;
  }
};

// `start`: (column, value) pairs of a MIP start (integers suffice); may be empty.
SolveOutcome solveWithCbc(const MilpModel& model, const SolveOptions& opt,
                          const std::vector<std::pair<int, double>>& start = {});

// The point with the start's integers fixed (the others at their bound nearest 0) and the
// LP over the continuous columns solved with Clp; empty when that LP is infeasible.
std::vector<double> fixedIntegerSolution(const MilpModel& model, const std::vector<std::pair<int, double>>& start);

// The objective of a MIP start: its integers fixed, the LP solved with Clp.
// Returns false when that LP is infeasible.
bool evaluateStart(const MilpModel& model, const std::vector<std::pair<int, double>>& start,
                   double& objective);

// The model's LP relaxation held in Clp for many solves that differ only in column
// bounds (branches of an enumeration): loaded once, each solve from the last basis
// (IEEE 123 model: about 0.45 s a branch; from scratch the infeasible ones took 1-10 s).
class LpRelaxation {
 public:
  explicit LpRelaxation(const MilpModel& model);
  ~LpRelaxation();
  LpRelaxation(const LpRelaxation&) = delete;
  LpRelaxation& operator=(const LpRelaxation&) = delete;
  void setColumnBounds(int col, double lb, double ub);
  enum class Result { Optimal, Infeasible, Failed };
  // Solves with the present bounds; `objective` is set when Optimal (in the model's sense).
  Result solve(double& objective);
  // Column `col`'s value in the last Optimal solve.
  double value(int col) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The bound of the model's LP relaxation (every integer continuous), solved with Clp:
// +inf when maximizing (-inf when minimizing) if that LP has no optimum.
double lpRelaxationBound(const MilpModel& model);

// One line for the log: status, size, time, gap, nodes, objective.
std::string describe(const SolveOutcome& o);

}  // namespace gei::milp
