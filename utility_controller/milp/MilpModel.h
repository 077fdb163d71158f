#pragma once
// A mixed-integer linear program as plain data: named columns with bounds and
// types, named rows lb <= a x <= ub, and a linear objective with a sense. Kept
// apart from any solver so that it can be validated, printed and checked.
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace gei::milp {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
// How far (relative to the gap's base) an incumbent may pass a bound before the bound is
// taken to be wrong: polishing lifts an incumbent by about the feasibility tolerance.
inline constexpr double kBoundSlack = 1e-6;

enum class ColumnType { Continuous, Binary, Integer };

struct Column {
  std::string name;
  double lb = 0.0;
  double ub = kInf;
  double obj = 0.0;
  ColumnType type = ColumnType::Continuous;
};

struct Term {
  int col = -1;
  double coef = 0.0;
};

struct Row {
  std::string name;
  double lb = -kInf;
  double ub = kInf;
  std::vector<Term> terms;
};

// The worst row or bound violation of a point, for checking what a solver returned.
struct Violation {
  double max_abs = 0.0;
  std::string where;  // name of the worst row or column ("" when none)
};

class MilpModel {
 public:
  bool maximize = true;
  double obj_offset = 0.0;
  std::vector<Column> columns;
  std::vector<Row> rows;

  int addColumn(std::string name, double lb, double ub, double obj = 0.0,
                ColumnType type = ColumnType::Continuous);
  int addBinary(std::string name, double obj = 0.0) {
    return addColumn(std::move(name), 0.0, 1.0, obj, ColumnType::Binary);
  }
  int addRow(std::string name, double lb, double ub, std::vector<Term> terms);

  int numIntegers() const;
  // Problems found (empty when the model is well formed): bad indices, NaN
  // coefficients, lb > ub, non-0/1 binary bounds, duplicate names.
  std::vector<std::string> validate() const;
  double objective(const std::vector<double>& x) const;
  // Columns whose objective terms are tie-breaks, not the quantity optimized (a gap is
  // relative to the objective without them).
  std::vector<int> tie_break_columns;
  // The denominator of a relative gap at x: |objective - tie-breaks|, at least 1e-9.
  double gapBase(const std::vector<double>& x) const;
  // Largest violation of rows, bounds and integrality at x.
  Violation check(const std::vector<double>& x) const;
};

}  // namespace gei::milp
