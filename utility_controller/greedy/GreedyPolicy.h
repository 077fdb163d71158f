#pragma once
// The greedy baseline the MPC must beat, a safe heuristic a utility could use. From the
// GFM blocks outward, it closes the ESW to the next unenergized neighbouring block, the
// block coming in without its houses; then it connects houses of energized blocks one by
// one, in id order, while the island stays safe: each GFM phase within its share of the
// rating and, off the TG, the step's RoCoF, nadir, band and settled frequency within the
// limits, by the MPC's algebra (common/dynamics/VsgResponse.h) and margins
// (mpc.frequency_margin, mpc.capacity_margin); a house that would break one waits. It
// merges islands through an SSW once both sides are energized (shifting each GFM's
// frequency reference to bring them together, unless that shift itself would break the
// RoCoF or nadir limit), and resynchronizes with the TG once it is back. A served house
// stays served: a passive house at its forecast, a GEI house at the point of its range
// nearest to zero net power; PVs are curtailed to the houses' load so that the
// GFMs never absorb a surplus. What it cannot decide (the served houses' own changes from
// one step to the next) it does not check.
#include <map>
#include <vector>

#include "common/scenario/Scenario.h"
#include "common/state/GridSnapshot.h"

namespace gei::greedy {


// Forecast available power of the scenario's PVs (by scenario PV index) for intervals
// 1..N; computed by the caller from its irradiance forecast.
using PvForecast = std::vector<std::vector<double>>;

state::PlanDecision planGreedy(const scenario::Scenario& s, const state::GridSnapshot& grid,
                               const std::map<int, state::FlexRange>& ranges,
                               const PvForecast& pv_forecast_kw);

}  // namespace gei::greedy
