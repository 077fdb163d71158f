#include "utility_controller/milp/MilpModel.h"

#include <algorithm>

#include <cmath>
#include <unordered_set>

namespace gei::milp {

int MilpModel::addColumn(std::string name, double lb, double ub, double obj, ColumnType type) {
  columns.push_back(Column{std::move(name), lb, ub, obj, type});
  return static_cast<int>(columns.size()) - 1;
}

int MilpModel::addRow(std::string name, double lb, double ub, std::vector<Term> terms) {
  rows.push_back(Row{std::move(name), lb, ub, std::move(terms)});
  return static_cast<int>(rows.size()) - 1;
}

int MilpModel::numIntegers() const {
  int n = 0;
  for (const auto& c : columns) n += c.type != ColumnType::Continuous ? 1 : 0;
  return n;
}

std::vector<std::string> MilpModel::validate() const {
  std::vector<std::string> problems;
  std::unordered_set<std::string> names;
  for (const auto& c : columns) {
    if (!names.insert(c.name).second) problems.push_back("duplicate column name " + c.name);
    if (std::isnan(c.lb) || std::isnan(c.ub) || c.lb > c.ub)
      problems.push_back("column " + c.name + ": bounds [" + std::to_string(c.lb) + ", " +
                         std::to_string(c.ub) + "] are empty");
    if (!std::isfinite(c.obj)) problems.push_back("column " + c.name + ": objective not finite");
    if (c.type == ColumnType::Binary && (c.lb < 0.0 || c.ub > 1.0))
      problems.push_back("binary column " + c.name + " has bounds outside [0, 1]");
  }
  names.clear();
  const int n = static_cast<int>(columns.size());
  for (const auto& r : rows) {
    if (!names.insert(r.name).second) problems.push_back("duplicate row name " + r.name);
    if (std::isnan(r.lb) || std::isnan(r.ub) || r.lb > r.ub)
      problems.push_back("row " + r.name + ": range [" + std::to_string(r.lb) + ", " +
                         std::to_string(r.ub) + "] is empty");
    std::unordered_set<int> seen;
    for (const auto& t : r.terms) {
      if (t.col < 0 || t.col >= n) {
        problems.push_back("row " + r.name + ": column index " + std::to_string(t.col) +
                           " out of range");
        continue;
      }
      if (!std::isfinite(t.coef))
        problems.push_back("row " + r.name + ": coefficient of " + columns[t.col].name +
                           " not finite");
      if (!seen.insert(t.col).second)
        problems.push_back("row " + r.name + ": column " + columns[t.col].name + " repeated");
    }
  }
  return problems;
}

double MilpModel::objective(const std::vector<double>& x) const {
  double v = obj_offset;
  for (std::size_t j = 0; j < columns.size() && j < x.size(); ++j) v += columns[j].obj * x[j];
  return v;
}

double MilpModel::gapBase(const std::vector<double>& x) const {
  double v = objective(x);
  for (int j : tie_break_columns)
    if (j >= 0 && static_cast<std::size_t>(j) < x.size()) v -= columns[static_cast<std::size_t>(j)].obj * x[static_cast<std::size_t>(j)];
  return std::max(1e-9, std::abs(v));
}

Violation MilpModel::check(const std::vector<double>& x) const {
  Violation worst;
  auto note = [&worst](double amount, const std::string& where) {
    if (amount > worst.max_abs) worst = Violation{amount, where};
  };
  if (x.size() != columns.size()) return Violation{kInf, "solution size"};
  for (std::size_t j = 0; j < columns.size(); ++j) {
    const auto& c = columns[j];
    note(c.lb - x[j], c.name);
    note(x[j] - c.ub, c.name);
    if (c.type != ColumnType::Continuous) note(std::abs(x[j] - std::round(x[j])), c.name);
  }
  for (const auto& r : rows) {
    double a = 0.0;
    for (const auto& t : r.terms) a += t.coef * x[static_cast<std::size_t>(t.col)];
    note(r.lb - a, r.name);
    note(a - r.ub, r.name);
  }
  return worst;
}

}  // namespace gei::milp
