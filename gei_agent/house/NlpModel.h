#pragma once
// A small nonlinear program as plain data: named variables and rows with bounds, linear
// terms, and the two nonlinear term kinds the house needs (bilinear products for the HVAC
// power equation, a smoothed |x| for the battery's charge/discharge split). Everything is
// evaluated, with exact first and second derivatives, by NlpEval; the Ipopt adapter
// (NlpSolver) only forwards to it.
#include <string>
#include <vector>

namespace gei::house {

struct NlpModel {
  struct Lin {
    int row, col;
    double coef;
  };
  struct Bilin {  // coef * x_i * x_j, i != j
    int row, i, j;
    double coef;
  };
  struct SmoothAbs {  // coef * sqrt(x_i^2 + delta^2)
    int row, i;
    double coef;
  };
  struct Square {  // objective: weight * (x_i - ref)^2
    int i;
    double weight, ref;
  };

  std::vector<std::string> var_names;
  std::vector<double> x_lo, x_hi;
  std::vector<std::string> row_names;
  std::vector<double> g_lo, g_hi;
  std::vector<Lin> lin;
  std::vector<Bilin> bilin;
  std::vector<SmoothAbs> sabs;
  double smooth_delta = 1e-3;
  std::vector<double> obj_lin;  // one per variable
  std::vector<Square> obj_sq;

  int addVar(std::string name, double lo, double hi);
  int addRow(std::string name, double lo, double hi);
  int numVars() const { return static_cast<int>(x_lo.size()); }
  int numRows() const { return static_cast<int>(g_lo.size()); }
  // Structural checks (indices in range, lo <= hi, finite coefficients); returns the
  // first problem found, empty when fine.
  std::string validate() const;
};

// Exact evaluation of the model, with fixed sparsity patterns built once.
class NlpEval {
 public:
  explicit NlpEval(const NlpModel& m);
  double objective(const double* x) const;
  void gradient(const double* x, double* grad) const;
  void constraints(const double* x, double* g) const;
  // Jacobian pattern (row, col) and values in the same order.
  const std::vector<int>& jacRows() const { return jac_row_; }
  const std::vector<int>& jacCols() const { return jac_col_; }
  void jacobian(const double* x, double* values) const;
  // Lower-triangle Hessian of sigma * f + sum lambda_r g_r.
  const std::vector<int>& hessRows() const { return hess_row_; }
  const std::vector<int>& hessCols() const { return hess_col_; }
  void hessian(const double* x, double sigma, const double* lambda, double* values) const;
  // Largest violation of a row or variable bound at x (0 when feasible).
  double maxViolation(const double* x) const;
  const NlpModel& model() const { return m_; }

 private:
  const NlpModel& m_;
  std::vector<int> jac_row_, jac_col_;
  std::vector<int> lin_slot_, bilin_slot_i_, bilin_slot_j_, sabs_slot_;
  std::vector<int> hess_row_, hess_col_;
  std::vector<int> hbilin_slot_, hsabs_slot_, hsq_slot_;
};

}  // namespace gei::house
