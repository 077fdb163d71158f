#include "gei_agent/house/NlpModel.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace gei::house {

int NlpModel::addVar(std::string name, double lo, double hi) {
  var_names.push_back(std::move(name));
  x_lo.push_back(lo);
  x_hi.push_back(hi);
  obj_lin.push_back(0.0);
  return numVars() - 1;
}

int NlpModel::addRow(std::string name, double lo, double hi) {
  row_names.push_back(std::move(name));
  g_lo.push_back(lo);
  g_hi.push_back(hi);
  return numRows() - 1;
}

std::string NlpModel::validate() const {
  const int n = numVars(), m = numRows();
  for (int i = 0; i < n; ++i) {
    if (!(x_lo[i] <= x_hi[i])) return "variable " + var_names[i] + ": lower bound above upper bound";
  }
  for (int r = 0; r < m; ++r) {
    if (!(g_lo[r] <= g_hi[r]) || !std::isfinite(g_lo[r]) || !std::isfinite(g_hi[r])) {
      return "row " + row_names[r] + ": bad bounds";
    }
  }
  auto bad_col = [n](int c) { return c < 0 || c >= n; };
  auto bad_row = [m](int r) { return r < 0 || r >= m; };
  for (const auto& t : lin) {
    if (bad_row(t.row) || bad_col(t.col) || !std::isfinite(t.coef)) return "bad linear term";
  }
  for (const auto& t : bilin) {
    if (bad_row(t.row) || bad_col(t.i) || bad_col(t.j) || t.i == t.j || !std::isfinite(t.coef)) {
      return "bad bilinear term";
    }
  }
  for (const auto& t : sabs) {
    if (bad_row(t.row) || bad_col(t.i) || !std::isfinite(t.coef)) return "bad smooth-abs term";
  }
  for (const auto& t : obj_sq) {
    if (bad_col(t.i) || !std::isfinite(t.weight) || !std::isfinite(t.ref) || t.weight < 0) {
      return "bad objective square term";
    }
  }
  for (double c : obj_lin) {
    if (!std::isfinite(c)) return "bad objective coefficient";
  }
  if (!(smooth_delta > 0.0)) return "smooth_delta must be positive";
  return {};
}

NlpEval::NlpEval(const NlpModel& m) : m_(m) {
  std::map<std::pair<int, int>, int> jac;
  auto jslot = [&](int r, int c) {
    auto [it, inserted] = jac.emplace(std::make_pair(r, c), static_cast<int>(jac_row_.size()));
    if (inserted) {
      jac_row_.push_back(r);
      jac_col_.push_back(c);
    }
    return it->second;
  };
  for (const auto& t : m.lin) lin_slot_.push_back(jslot(t.row, t.col));
  for (const auto& t : m.bilin) {
    bilin_slot_i_.push_back(jslot(t.row, t.i));
    bilin_slot_j_.push_back(jslot(t.row, t.j));
  }
  for (const auto& t : m.sabs) sabs_slot_.push_back(jslot(t.row, t.i));

  std::map<std::pair<int, int>, int> hess;
  auto hslot = [&](int a, int b) {
    const int r = std::max(a, b), c = std::min(a, b);
    auto [it, inserted] = hess.emplace(std::make_pair(r, c), static_cast<int>(hess_row_.size()));
    if (inserted) {
      hess_row_.push_back(r);
      hess_col_.push_back(c);
    }
    return it->second;
  };
  for (const auto& t : m.bilin) hbilin_slot_.push_back(hslot(t.i, t.j));
  for (const auto& t : m.sabs) hsabs_slot_.push_back(hslot(t.i, t.i));
  for (const auto& t : m.obj_sq) hsq_slot_.push_back(hslot(t.i, t.i));
}

double NlpEval::objective(const double* x) const {
  double f = 0.0;
  for (int i = 0; i < m_.numVars(); ++i) f += m_.obj_lin[static_cast<std::size_t>(i)] * x[i];
  for (const auto& t : m_.obj_sq) f += t.weight * (x[t.i] - t.ref) * (x[t.i] - t.ref);
  return f;
}

void NlpEval::gradient(const double* x, double* grad) const {
  for (int i = 0; i < m_.numVars(); ++i) grad[i] = m_.obj_lin[static_cast<std::size_t>(i)];
  for (const auto& t : m_.obj_sq) grad[t.i] += 2.0 * t.weight * (x[t.i] - t.ref);
}

void NlpEval::constraints(const double* x, double* g) const {
  const double d2 = m_.smooth_delta * m_.smooth_delta;
  std::fill(g, g + m_.numRows(), 0.0);
  for (const auto& t : m_.lin) g[t.row] += t.coef * x[t.col];
  for (const auto& t : m_.bilin) g[t.row] += t.coef * x[t.i] * x[t.j];
  for (const auto& t : m_.sabs) g[t.row] += t.coef * std::sqrt(x[t.i] * x[t.i] + d2);
}

void NlpEval::jacobian(const double* x, double* values) const {
  const double d2 = m_.smooth_delta * m_.smooth_delta;
  std::fill(values, values + jac_row_.size(), 0.0);
  for (std::size_t k = 0; k < m_.lin.size(); ++k) values[lin_slot_[k]] += m_.lin[k].coef;
  for (std::size_t k = 0; k < m_.bilin.size(); ++k) {
    const auto& t = m_.bilin[k];
    values[bilin_slot_i_[k]] += t.coef * x[t.j];
    values[bilin_slot_j_[k]] += t.coef * x[t.i];
  }
  for (std::size_t k = 0; k < m_.sabs.size(); ++k) {
    const auto& t = m_.sabs[k];
    values[sabs_slot_[k]] += t.coef * x[t.i] / std::sqrt(x[t.i] * x[t.i] + d2);
  }
}

void NlpEval::hessian(const double* x, double sigma, const double* lambda, double* values) const {
  const double d2 = m_.smooth_delta * m_.smooth_delta;
  std::fill(values, values + hess_row_.size(), 0.0);
  for (std::size_t k = 0; k < m_.bilin.size(); ++k) {
    const auto& t = m_.bilin[k];
    values[hbilin_slot_[k]] += lambda[t.row] * t.coef;
  }
  for (std::size_t k = 0; k < m_.sabs.size(); ++k) {
    const auto& t = m_.sabs[k];
    const double s2 = x[t.i] * x[t.i] + d2;
    values[hsabs_slot_[k]] += lambda[t.row] * t.coef * d2 / (s2 * std::sqrt(s2));
  }
  for (std::size_t k = 0; k < m_.obj_sq.size(); ++k) {
    values[hsq_slot_[k]] += sigma * 2.0 * m_.obj_sq[k].weight;
  }
}

double NlpEval::maxViolation(const double* x) const {
  double v = 0.0;
  for (int i = 0; i < m_.numVars(); ++i) {
    const auto s = static_cast<std::size_t>(i);
    if (!std::isfinite(x[i])) return INFINITY;
    v = std::max({v, m_.x_lo[s] - x[i], x[i] - m_.x_hi[s]});
  }
  std::vector<double> g(static_cast<std::size_t>(m_.numRows()));
  constraints(x, g.data());
  for (std::size_t r = 0; r < g.size(); ++r) {
    if (!std::isfinite(g[r])) return INFINITY;
    v = std::max({v, m_.g_lo[r] - g[r], g[r] - m_.g_hi[r]});
  }
  return v;
}

}  // namespace gei::house
