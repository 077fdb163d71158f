#pragma once
// What grid_sim accepts from a house's MeterReading before it enters the power flow: a
// known house, finite values, and a size a house service can carry. Plain logic, so
// that it is tested without DDS.
#include <string>

#include "common/scenario/Scenario.h"

namespace gei::gridsim {

// Largest apparent power a house's service drop carries (200 A at 240 V is 48 kVA; twice
// that leaves room for any real house and still stops a corrupted reading).
inline constexpr double kMaxHouseKva = 100.0;

// Empty when the reading is usable, else why not (naming the house and the value).
std::string meterReadingProblem(const scenario::Scenario& s, int house_id, int step, double p_kw, double q_kvar);

}  // namespace gei::gridsim
