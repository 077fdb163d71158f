#pragma once
// The greedy baseline the MPC must beat. From the GFM blocks outward, it closes the ESW
// to the next unenergized neighbouring block while the island's forecast net load stays
// within its sources' capacity; it merges islands through an SSW once both sides are
// energized, and resynchronizes with the TG once it is back. Every house in an energized
// block is served: a passive house at its forecast, a GEI house at the point of its
// range nearest to zero net power; PVs are curtailed to the houses' load so that the
// GFMs never absorb a surplus. It knows nothing of frequency dynamics: it shifts each
// GFM's frequency reference only to bring islands together before an SSW closes.
#include <map>
#include <vector>

#include "common/scenario/Scenario.h"
#include "common/state/GridSnapshot.h"

namespace gei::greedy {

struct GreedyOptions {
  double capacity_margin = 0.9;  // use at most this share of the sources' capacity
};

// Forecast available power of the scenario's PVs (by scenario PV index) for intervals
// 1..N; computed by the caller from its irradiance forecast.
using PvForecast = std::vector<std::vector<double>>;

state::PlanDecision planGreedy(const scenario::Scenario& s, const state::GridSnapshot& grid,
                               const std::map<int, state::FlexRange>& ranges,
                               const PvForecast& pv_forecast_kw, const GreedyOptions& options = {});

}  // namespace gei::greedy
