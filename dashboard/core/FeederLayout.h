#pragma once
// What the page draws that does not change during a run: the feeder's buses and lines at
// their coordinates (the DSS file's Buscoords), each with its block, the switches with
// their type, the sources (GFMs, PVs, the transmission grid), where the houses are and
// which have GEI, the limits the strip charts draw, and the run's clock.
#include <nlohmann/json.hpp>

#include "common/feeder/FeederModel.h"
#include "common/scenario/Scenario.h"

namespace gei::dashboard {

// Throws InputError when the scenario names a bus the feeder has no coordinates for.
nlohmann::json feederLayout(const scenario::Scenario& s, const feeder::FeederModel& feeder);

}  // namespace gei::dashboard
