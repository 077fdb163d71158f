#include "utility_controller/milp/CbcAdapter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "CbcModel.hpp"
#include "CbcSolver.hpp"
#include "CoinError.hpp"
#include "CoinPackedMatrix.hpp"
#include "OsiClpSolverInterface.hpp"

namespace gei::milp {

const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::Optimal: return "optimal";
    case SolveStatus::TimeLimit: return "time_limit";
    case SolveStatus::Feasible: return "feasible";
    case SolveStatus::Infeasible: return "infeasible";
    case SolveStatus::NoSolution: return "no_solution";
    case SolveStatus::Error: return "error";
  }
  return "?";
}

namespace {

double finiteOr(double v, double inf) {
  if (v == kInf) return inf;
  if (v == -kInf) return -inf;
  return v;
}

// The model loaded into Clp, objective negated when maximizing (CBC minimizes).
void load(const MilpModel& m, OsiClpSolverInterface& s) {
  const double inf = s.getInfinity();
  const double sense = m.maximize ? -1.0 : 1.0;
  // The row-ordered matrix built in one piece: appending row by row reallocates and
  // copies the whole matrix each time (CoinPackedMatrix keeps no spare room by default),
  // which was more than half of a 23k-row solve. A column twice in a row is summed.
  std::vector<CoinBigIndex> start{0};
  std::vector<int> index, length;
  std::vector<double> element, rlb, rub;
  std::vector<int> slot(m.columns.size(), -1);  // where a column sits in the current row
  for (const auto& r : m.rows) {
    const auto row_start = static_cast<CoinBigIndex>(index.size());
    for (const auto& t : r.terms) {
      if (t.col < 0 || t.col >= static_cast<int>(m.columns.size()))
        throw std::invalid_argument("row " + r.name + ": column index " + std::to_string(t.col) + " out of range");
      if (slot[t.col] >= row_start) {
        element[slot[t.col]] += t.coef;
        continue;
      }
      slot[t.col] = static_cast<int>(index.size());
      index.push_back(t.col);
      element.push_back(t.coef);
    }
    length.push_back(static_cast<int>(index.size()) - row_start);
    start.push_back(static_cast<CoinBigIndex>(index.size()));
    rlb.push_back(finiteOr(r.lb, inf));
    rub.push_back(finiteOr(r.ub, inf));
  }
  const CoinPackedMatrix a(false, static_cast<int>(m.columns.size()), static_cast<int>(m.rows.size()),
                           static_cast<CoinBigIndex>(index.size()), element.data(), index.data(), start.data(),
                           length.data());
  std::vector<double> clb, cub, obj;
  for (const auto& c : m.columns) {
    clb.push_back(finiteOr(c.lb, inf));
    cub.push_back(finiteOr(c.ub, inf));
    obj.push_back(sense * c.obj);
  }
  s.loadProblem(a, clb.data(), cub.data(), obj.data(), rlb.data(), rub.data());
  for (std::size_t j = 0; j < m.columns.size(); ++j) {
    if (m.columns[j].type != ColumnType::Continuous) s.setInteger(static_cast<int>(j));
    s.setColName(static_cast<int>(j), m.columns[j].name);
  }
  // Clp's presolve needs row names whenever column names are set (the MIP
  // start is matched by column name).
  for (std::size_t i = 0; i < m.rows.size(); ++i) s.setRowName(static_cast<int>(i), m.rows[i].name);
  s.messageHandler()->setLogLevel(0);
}

// Integers rounded and fixed, the LP re-solved: removes CBC's integrality and
// primal tolerances from the point. Empty when the fixed LP is infeasible.
std::vector<double> polish(const MilpModel& m, const std::vector<double>& x) {
  OsiClpSolverInterface s;
  load(m, s);
  for (std::size_t j = 0; j < m.columns.size(); ++j)
    if (m.columns[j].type != ColumnType::Continuous) {
      const double v = std::clamp(std::round(x[j]), m.columns[j].lb, m.columns[j].ub);
      s.setColBounds(static_cast<int>(j), v, v);
    }
  for (std::size_t j = 0; j < m.columns.size(); ++j) s.setContinuous(static_cast<int>(j));
  s.setColSolution(x.data());
  // With the integers fixed most big-M rows are bounds or redundant: Clp's presolve
  // removes them (about 5x faster on the IEEE 123 model).
  s.setHintParam(OsiDoPresolveInInitial, true, OsiHintDo);
  s.initialSolve();
  if (!s.isProvenOptimal()) return {};
  const double* sol = s.getColSolution();
  std::vector<double> out(sol, sol + m.columns.size());
  for (std::size_t j = 0; j < m.columns.size(); ++j)
    if (m.columns[j].type != ColumnType::Continuous) out[j] = std::round(x[j]);
  return out;
}

struct RawResult {
  bool ok = false;  // CbcMain1 ran
  std::vector<double> x;
  double objective = 0.0, bound = 0.0;
  long nodes = 0;
  bool proven_infeasible = false;
  bool proven_optimal = false;
  bool time_limited = false;
  bool used_start = false;
  std::string error;
};

RawResult runCbc(const MilpModel& m, const SolveOptions& opt, bool preprocess,
                 const std::vector<std::pair<int, double>>& start) {
  RawResult r;
  try {
    OsiClpSolverInterface solver;
    load(m, solver);
    CbcModel model(solver);
    CbcMain0(model);
    model.messageHandler()->setLogLevel(opt.log_level);
    if (!start.empty()) {
      std::vector<std::pair<std::string, double>> ms;
      ms.reserve(start.size());
      for (const auto& [col, v] : start)
        if (col >= 0 && col < static_cast<int>(m.columns.size())) ms.emplace_back(m.columns[col].name, v);
      model.setMIPStart(ms);
      r.used_start = true;
    }
    const int threads = opt.threads > 1 ? opt.threads + (opt.deterministic ? 100 : 0) : 0;
    std::vector<std::string> args = {"gei_milp",
                                     "-log", std::to_string(opt.log_level),
                                     "-timeMode", "elapsed",  // wall-clock limit, not CPU
                                     "-seconds", std::to_string(opt.time_limit_s),
                                     "-ratioGap", std::to_string(opt.rel_gap),
                                     "-threads", std::to_string(threads),
                                     "-preprocess", preprocess ? "sos" : "off",
                                     "-solve", "-quit"};
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    CbcMain1(static_cast<int>(argv.size()), argv.data(), model);
    r.ok = true;
    r.nodes = model.getNodeCount();
    r.proven_infeasible = model.isProvenInfeasible();
    r.proven_optimal = model.isProvenOptimal();
    r.time_limited = model.isSecondsLimitReached() || model.secondaryStatus() == 4;
    const double sense = m.maximize ? -1.0 : 1.0;
    r.bound = sense * model.getBestPossibleObjValue();
    const double* best = model.bestSolution();
    if (best != nullptr && model.getNumCols() == static_cast<int>(m.columns.size())) {
      r.x.assign(best, best + m.columns.size());
      r.objective = sense * model.getObjValue();
    }
  } catch (const CoinError& e) {
    r.error = "CBC: " + e.message() + " (" + e.methodName() + ")";
  } catch (const std::exception& e) {
    r.error = std::string("CBC: ") + e.what();
  } catch (...) {
    r.error = "CBC: unknown exception";
  }
  return r;
}

}  // namespace

SolveOutcome solveWithCbc(const MilpModel& model, const SolveOptions& opt,
                          const std::vector<std::pair<int, double>>& start) {
  const auto t0 = std::chrono::steady_clock::now();
  SolveOutcome o;
  o.rows = static_cast<int>(model.rows.size());
  o.columns = static_cast<int>(model.columns.size());
  o.integers = model.numIntegers();
  if (const auto problems = model.validate(); !problems.empty()) {
    o.status = SolveStatus::Error;
    o.message = "invalid model: " + problems.front();
    return o;
  }
  // CBC 2.10.8 segfaults in CglPreProcess::postProcess when a MIP start and a
  // time limit meet preprocessing (seen on the IEEE-123-sized instance): with a
  // start, solve without preprocessing.
  bool preprocess = opt.preprocess && start.empty();
  for (int attempt = 0; attempt < 2; ++attempt) {
    // A re-solve gets what is left of the limit (at least a quarter of it), not all again.
    SolveOptions attempt_opt = opt;
    if (attempt > 0)
      attempt_opt.time_limit_s = std::max(0.25 * opt.time_limit_s,
                                          opt.time_limit_s - std::chrono::duration<double>(
                                                                 std::chrono::steady_clock::now() - t0).count());
    RawResult r = runCbc(model, attempt_opt, preprocess, start);
    o.nodes += r.nodes;
    o.used_start = r.used_start;
    if (!r.ok) {
      o.status = SolveStatus::Error;
      o.message = r.error;
      break;
    }
    if (r.x.empty()) {
      if (r.proven_infeasible && preprocess) {  // preprocessing can claim this wrongly
        o.message = "infeasible with preprocessing; re-solving without";
        preprocess = false;
        o.resolved_without_preprocessing = true;
        continue;
      }
      o.status = r.proven_infeasible ? SolveStatus::Infeasible : SolveStatus::NoSolution;
      o.best_bound = r.bound;
      break;
    }
    // CBC's point with integers rounded; polished (fixed-integer LP) only when
    // that fails the check.
    std::vector<double> x = r.x;
    for (std::size_t j = 0; j < x.size(); ++j)
      if (model.columns[j].type != ColumnType::Continuous) x[j] = std::round(x[j]);
    Violation v = model.check(x);
    if (v.max_abs > opt.feasibility_tol) {
      x = polish(model, r.x);
      v = x.empty() ? Violation{kInf, "fixed-integer LP infeasible"} : model.check(x);
    }
    const double obj = x.empty() ? 0.0 : model.objective(x);
    const bool wrong = v.max_abs > opt.feasibility_tol ||
                       std::abs(obj - r.objective) > 1e-4 * (1.0 + std::abs(r.objective));
    o.max_violation = v.max_abs;
    o.worst_row = v.where;
    if (wrong && preprocess) {
      o.message = "returned point failed the check (" + v.where + ", objective " +
                  std::to_string(obj) + " vs " + std::to_string(r.objective) +
                  "); re-solving without preprocessing";
      preprocess = false;
      o.resolved_without_preprocessing = true;
      continue;
    }
    if (v.max_abs > opt.feasibility_tol) {
      o.status = SolveStatus::Error;
      o.message = "solution violates " + v.where + " by " + std::to_string(v.max_abs);
      break;
    }
    o.x = std::move(x);
    o.objective = obj;
    // The bound is CBC's. Polishing may lift the incumbent past it by the feasibility
    // tolerance's worth; more than that means the bound is wrong, which is reported, not
    // hidden behind a zero gap.
    o.best_bound = r.bound;
    const double past = model.maximize ? obj - r.bound : r.bound - obj;
    const double base = model.gapBase(o.x);
    if (past > kBoundSlack * base) {
      o.status = SolveStatus::Feasible;
      o.gap = kInf;
      o.message = "CBC's bound " + std::to_string(r.bound) + " is past the returned objective " + std::to_string(obj) +
                  ": the bound is not valid, the plan's gap is unknown";
      break;
    }
    o.gap = std::max(0.0, -past) / base;
    if (o.gap <= opt.rel_gap) o.status = SolveStatus::Optimal;
    else o.status = r.time_limited ? SolveStatus::TimeLimit : SolveStatus::Feasible;
    break;
  }
  o.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

std::vector<double> fixedIntegerSolution(const MilpModel& model, const std::vector<std::pair<int, double>>& start) {
  try {
    std::vector<double> x(model.columns.size(), 0.0);
    for (std::size_t j = 0; j < model.columns.size(); ++j)
      x[j] = std::clamp(0.0, model.columns[j].lb, model.columns[j].ub);
    for (const auto& [col, v] : start)
      if (col >= 0 && col < static_cast<int>(x.size())) x[static_cast<std::size_t>(col)] = v;
    return polish(model, x);
  } catch (...) {  // CoinError and friends: the start is simply not usable
    return {};
  }
}

bool evaluateStart(const MilpModel& model, const std::vector<std::pair<int, double>>& start,
                   double& objective) {
  const std::vector<double> sol = fixedIntegerSolution(model, start);
  if (sol.empty()) return false;
  objective = model.objective(sol);
  return true;
}

struct LpRelaxation::Impl {
  OsiClpSolverInterface solver;
  double sense = 1.0;  // the model's objective = sense * Clp's
  bool solved = false;
};

LpRelaxation::LpRelaxation(const MilpModel& model) : impl_(std::make_unique<Impl>()) {
  load(model, impl_->solver);
  for (std::size_t j = 0; j < model.columns.size(); ++j) impl_->solver.setContinuous(static_cast<int>(j));
  impl_->sense = model.maximize ? -1.0 : 1.0;
  // Presolve for the first solve only: most big-M rows are redundant there; in the
  // re-solves it made an enumeration on IEEE 123 twice as slow (39 s against 19 s).
  impl_->solver.setHintParam(OsiDoPresolveInInitial, true, OsiHintDo);
}

LpRelaxation::~LpRelaxation() = default;

void LpRelaxation::setColumnBounds(int col, double lb, double ub) {
  impl_->solver.setColBounds(col, finiteOr(lb, impl_->solver.getInfinity()), finiteOr(ub, impl_->solver.getInfinity()));
}

LpRelaxation::Result LpRelaxation::solve(double& objective) {
  try {
    auto& s = impl_->solver;
    if (impl_->solved) s.resolve();
    else s.initialSolve();
    impl_->solved = true;
    if (s.isProvenOptimal()) {
      objective = impl_->sense * s.getObjValue();
      return Result::Optimal;
    }
    if (s.isProvenPrimalInfeasible()) return Result::Infeasible;
  } catch (...) {  // CoinError and friends
  }
  return Result::Failed;
}

double LpRelaxation::value(int col) const { return impl_->solver.getColSolution()[col]; }

double lpRelaxationBound(const MilpModel& model) {
  LpRelaxation lp(model);
  double v = 0.0;
  return lp.solve(v) == LpRelaxation::Result::Optimal ? v : (model.maximize ? kInf : -kInf);
}

std::string describe(const SolveOutcome& o) {
  std::ostringstream s;
  s << "milp " << toString(o.status) << ": rows " << o.rows << ", columns " << o.columns
    << ", integers " << o.integers << ", time " << o.time_s << " s, gap " << 100.0 * o.gap
    << " %, nodes " << o.nodes << ", objective " << o.objective << ", max violation "
    << o.max_violation;
  if (o.used_start) s << ", MIP start given";
  if (o.resolved_without_preprocessing) s << ", re-solved without preprocessing";
  if (!o.message.empty()) s << " (" << o.message << ")";
  return s.str();
}

}  // namespace gei::milp
