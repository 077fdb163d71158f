#pragma once
// Constructive MIP starts, so that CBC always has an incumbent to keep at its
// time limit (on the IEEE-123-sized instance its own heuristics found none in
// 60 s from a cold start).
#include <utility>
#include <vector>

#include "utility_controller/milp/BlackStartInput.h"
#include "utility_controller/milp/BlackStartModel.h"

namespace gei::milp {

using MipStart = std::vector<std::pair<int, double>>;

// Hold the present state: no switch operation, no new block, no new pickup.
// Feasible whenever the present state is (the shed slack covers the rest).
MipStart holdStart(const BlackStartInput& in, const BlackStartModel& model);

// Grow every island along its ESWs, one block per interval, in breadth-first
// order from the energized blocks and the GFM blocks (started in interval 1);
// each dead block is closed in from one parent only; SSWs stay open; passive
// houses are picked up within a per-island step, capacity and energy budget.
// May be infeasible (RoCoF, energy):
// evaluate it before use.
MipStart greedyStart(const BlackStartInput& in, const BlackStartModel& model);

}  // namespace gei::milp
