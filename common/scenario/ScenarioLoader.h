#pragma once
#include <string>

#include "common/scenario/Scenario.h"

namespace gei::scenario {

// Reads and validates a scenario file. Throws gei::InputError whose message names the
// file, the line, the field and what was expected. Unknown keys are errors.
Scenario loadScenario(const std::string& path);

// Consistency checks beyond single fields (every bus in one block, switches between
// two different blocks, houses on known buses, ...). Called by loadScenario.
void validateScenario(const Scenario& s);

// Houses with GEI at the scenario's penetration: a seeded ordering of all houses, of
// which the first round(p/100 * n) have GEI, so that a higher penetration keeps every
// GEI house of a lower one (comparable sweeps). Sorted by id.
std::vector<int> geiHouses(const Scenario& s);
bool hasGei(const Scenario& s, int house_id);

}  // namespace gei::scenario
