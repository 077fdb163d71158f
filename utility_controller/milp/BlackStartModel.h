#pragma once
// The paper's black-start MPC (Section IV) as a MILP over intervals 1..N, built
// from a BlackStartInput by one function per constraint family (see
// BlackStartModel.cpp, each function quotes its equation). Columns and rows carry
// readable names such as `rocof_def[gfm=BESS1,k=3]` (k = interval 1..N).
#include <array>
#include <vector>

#include "utility_controller/milp/BlackStartInput.h"
#include "utility_controller/milp/MilpModel.h"

namespace gei::milp {

// Column indices of the model's variables; vectors indexed [entity][k-1] and
// -1 where a variable does not exist (absent phase, GEI house pickup).
struct ModelIndex {
  int n = 0;
  std::vector<std::vector<int>> sw_closed;   // y^L of each switch
  std::vector<std::vector<int>> sw_closing;  // c = y[k] - y[k-1]
  std::vector<std::vector<int>> ssw_sync;    // z of SSW_1 (-1 for ESW)
  std::vector<std::vector<int>> block_on;    // y^BB
  std::vector<std::vector<int>> block_f_hz;  // island frequency seen by the block
  struct GfmCols {
    std::array<std::vector<int>, 3> p_kw, q_kvar;
    std::vector<int> e_kwh, dv_pu2, dfqss_hz, f_hz, shift_hz, shift_eff_hz, delta, rocof, nadir;
  };
  std::vector<GfmCols> gfm;
  std::vector<std::vector<int>> pv_kw;
  std::vector<std::vector<int>> house_kw, house_on, house_shed_kw;
  std::array<std::vector<int>, 3> tg_p_kw, tg_q_kvar;
  std::vector<std::array<std::vector<int>, 3>> line_p_kw, line_q_kvar;  // [line][phase][k]
  // Voltage columns hold kVScale * v (v = |V|^2 in pu^2), also dv_pu2.
  static constexpr double kVScale = 1e4;
  std::vector<std::array<std::vector<int>, 3>> bus_v_pu2;              // [bus][phase][k]
};

struct BlackStartModel {
  MilpModel milp;
  ModelIndex index;
};

// Builds the model; throws gei::InputError listing validate()'s problems.
BlackStartModel buildBlackStartModel(const BlackStartInput& in);

// Radial error of the inscribed regular polygon used for the quadratic limits:
// the polygon lies inside the circle and reaches at least cos(pi/sides) of its
// radius in every direction (16 sides: 1.92 %).
double polygonRadialError(int sides);

}  // namespace gei::milp
