#pragma once
// Direct solution of LinDist3Flow for one topology and given nodal powers:
// islands must be radial with one source each (a tree walk: sum the powers up,
// then the voltages down). Used to check the linear model against the AC power
// flow; the MILP writes the same equations itself.
#include <string>
#include <vector>

#include "utility_controller/lindist/LinDistModel.h"

namespace gei::lindist {

struct LinDistSource {
  std::string bus;
  double v_pu = 1.0;
};

struct LinDistSolution {
  std::vector<std::array<double, 3>> v_pu;   // per bus, [phase-1]; 0 where not energized / no phase
  std::vector<bool> energized;               // per bus
  std::vector<std::array<double, 3>> p_kw, q_kvar;  // per branch, flow from -> to
  std::vector<int> island_of_bus;            // index into sources, -1 if none
};

// branch_closed: one flag per model branch (switch states; a disabled tie is
// simply false). Throws InputError when an island has a loop or two sources.
LinDistSolution solveLinDist(const LinDistModel& model, const std::vector<bool>& branch_closed,
                             const std::vector<LinDistSource>& sources, const std::vector<NodalPower>& powers);

}  // namespace gei::lindist
