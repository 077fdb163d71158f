#include "gei_agent/house/NlpSolver.h"

#include "gei_agent/house/CoarseRusage.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <exception>

namespace gei::house {

const char* toString(NlpStatus s) {
  switch (s) {
    case NlpStatus::kOptimal: return "optimal";
    case NlpStatus::kAcceptable: return "acceptable";
    case NlpStatus::kInfeasible: return "infeasible";
    case NlpStatus::kIterationLimit: return "iteration_limit";
    case NlpStatus::kFailed: return "failed";
  }
  return "failed";
}

namespace {

using Ipopt::Index;
using Ipopt::Number;

class ModelTnlp : public Ipopt::TNLP {
 public:
  ModelTnlp(const NlpEval& eval, const NlpPoint& start, NlpResult& out)
      : eval_(eval), m_(eval.model()), start_(start), out_(out) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = m_.numVars();
    m = m_.numRows();
    nnz_jac_g = static_cast<Index>(eval_.jacRows().size());
    nnz_h_lag = static_cast<Index>(eval_.hessRows().size());
    style = TNLP::C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    std::copy(m_.x_lo.begin(), m_.x_lo.begin() + n, x_l);
    std::copy(m_.x_hi.begin(), m_.x_hi.begin() + n, x_u);
    std::copy(m_.g_lo.begin(), m_.g_lo.begin() + m, g_l);
    std::copy(m_.g_hi.begin(), m_.g_hi.begin() + m, g_u);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x) std::copy(start_.x.begin(), start_.x.begin() + n, x);
    if (init_z) {
      if (!start_.hasDuals()) return false;
      std::copy(start_.z_lo.begin(), start_.z_lo.begin() + n, z_L);
      std::copy(start_.z_hi.begin(), start_.z_hi.begin() + n, z_U);
    }
    if (init_lambda) {
      if (!start_.hasDuals()) return false;
      std::copy(start_.lambda.begin(), start_.lambda.begin() + m, lambda);
    }
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    obj = eval_.objective(x);
    return std::isfinite(obj);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    eval_.gradient(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    eval_.constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = eval_.jacRows()[static_cast<std::size_t>(k)];
        jCol[k] = eval_.jacCols()[static_cast<std::size_t>(k)];
      }
    } else {
      eval_.jacobian(x, values);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool, Index nele,
              Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = eval_.hessRows()[static_cast<std::size_t>(k)];
        jCol[k] = eval_.hessCols()[static_cast<std::size_t>(k)];
      }
    } else {
      eval_.hessian(x, sigma, lambda, values);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    out_.point.x.assign(x, x + n);
    out_.point.z_lo.assign(z_L, z_L + n);
    out_.point.z_hi.assign(z_U, z_U + n);
    out_.point.lambda.assign(lambda, lambda + m);
    out_.objective = obj_value;
    switch (status) {
      case Ipopt::SUCCESS: out_.status = NlpStatus::kOptimal; break;
      case Ipopt::STOP_AT_ACCEPTABLE_POINT: out_.status = NlpStatus::kAcceptable; break;
      case Ipopt::LOCAL_INFEASIBILITY: out_.status = NlpStatus::kInfeasible; break;
      case Ipopt::MAXITER_EXCEEDED:
      case Ipopt::CPUTIME_EXCEEDED: out_.status = NlpStatus::kIterationLimit; break;
      default: out_.status = NlpStatus::kFailed; break;
    }
  }

 private:
  const NlpEval& eval_;
  const NlpModel& m_;
  const NlpPoint& start_;
  NlpResult& out_;
};

}  // namespace

struct NlpSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  bool ok = false;
  std::string init_message;
  std::string mu_strategy;  // of cold starts
};

NlpSolver::NlpSolver(NlpOptions opt) : impl_(std::make_unique<Impl>()) {
  (void)kernelRusageCalls();  // links CoarseRusage.cpp: Ipopt's timing at 1 ms resolution
  try {
    impl_->app = IpoptApplicationFactory();
    auto o = impl_->app->Options();
    o->SetIntegerValue("print_level", opt.print_level);
    o->SetStringValue("sb", "yes");  // no banner
    o->SetNumericValue("tol", opt.tol);
    o->SetNumericValue("constr_viol_tol", opt.constr_viol_tol);
    o->SetNumericValue("acceptable_tol", 1e-6);
    o->SetNumericValue("acceptable_constr_viol_tol", 1e-6);
    o->SetIntegerValue("max_iter", opt.max_iter);
    o->SetNumericValue("max_cpu_time", opt.max_cpu_s);
    o->SetStringValue("linear_solver", "mumps");
    // MUMPS reserves 1000 % extra workspace by default; on these small KKT systems the
    // allocation dominated (sys time), 100 % is ample.
    o->SetIntegerValue("mumps_mem_percent", 100);
    o->SetStringValue("hessian_approximation", "exact");
    o->SetStringValue("mu_strategy", opt.mu_strategy);
    impl_->mu_strategy = opt.mu_strategy;
    o->SetStringValue("mu_oracle", opt.mu_oracle);
    // No options file: an ipopt.opt in the working directory must not change the houses' solves.
    impl_->ok = impl_->app->Initialize(std::string()) == Ipopt::Solve_Succeeded;
    if (!impl_->ok) impl_->init_message = "Ipopt initialization failed";
  } catch (const std::exception& e) {
    impl_->ok = false;
    impl_->init_message = std::string("Ipopt initialization threw: ") + e.what();
  } catch (...) {
    impl_->ok = false;
    impl_->init_message = "Ipopt initialization threw";
  }
}

NlpSolver::~NlpSolver() = default;

NlpResult NlpSolver::solve(const NlpModel& model, const NlpPoint& start) {
  NlpResult out;
  if (!impl_->ok) {
    out.message = impl_->init_message;
    return out;
  }
  if (const std::string err = model.validate(); !err.empty()) {
    out.message = "model invalid: " + err;
    return out;
  }
  if (start.x.size() != static_cast<std::size_t>(model.numVars()) ||
      (start.hasDuals() && (start.lambda.size() != static_cast<std::size_t>(model.numRows()) ||
                            start.z_lo.size() != start.x.size() || start.z_hi.size() != start.x.size()))) {
    out.message = "start point of wrong size";
    return out;
  }
  try {
    NlpEval eval(model);
    auto o = impl_->app->Options();
    if (start.hasDuals()) {
      o->SetStringValue("warm_start_init_point", "yes");
      // Measured on the house problems: pushes and mu_init of 1e-3 beat 1e-6 and 1e-2.
      const double push = 1e-3, mu0 = 1e-3;
      o->SetNumericValue("warm_start_bound_push", push);
      o->SetNumericValue("warm_start_bound_frac", push);
      o->SetNumericValue("warm_start_slack_bound_push", push);
      o->SetNumericValue("warm_start_slack_bound_frac", push);
      o->SetNumericValue("warm_start_mult_bound_push", push);
      o->SetNumericValue("mu_init", mu0);
      // From a warm start the monotone barrier update needs no more iterations than the
      // adaptive one and skips its quality-function probes: 53 -> 42-49 ms per house-step.
      o->SetStringValue("mu_strategy", "monotone");
    } else {
      o->SetStringValue("mu_strategy", impl_->mu_strategy);
      o->SetStringValue("warm_start_init_point", "no");
      o->SetNumericValue("mu_init", 0.1);
    }
    Ipopt::SmartPtr<Ipopt::TNLP> tnlp = new ModelTnlp(eval, start, out);
    const Ipopt::ApplicationReturnStatus rs = impl_->app->OptimizeTNLP(tnlp);
    if (auto stats = impl_->app->Statistics(); Ipopt::IsValid(stats)) out.iterations = stats->IterationCount();
    if (out.point.x.size() == static_cast<std::size_t>(model.numVars())) {
      out.max_violation = eval.maxViolation(out.point.x.data());
    } else {
      out.status = NlpStatus::kFailed;
      out.max_violation = INFINITY;
    }
    out.message = "ipopt return status " + std::to_string(static_cast<int>(rs));
  } catch (const std::exception& e) {
    out.status = NlpStatus::kFailed;
    out.message = std::string("Ipopt threw: ") + e.what();
  } catch (...) {
    out.status = NlpStatus::kFailed;
    out.message = "Ipopt threw an unknown exception";
  }
  return out;
}

}  // namespace gei::house
