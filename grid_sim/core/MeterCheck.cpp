#include "grid_sim/core/MeterCheck.h"

#include <cmath>

namespace gei::gridsim {

std::string meterReadingProblem(const scenario::Scenario& s, int house_id, int step, double p_kw, double q_kvar) {
  const std::string who = "MeterReading of house " + std::to_string(house_id) + " at step " + std::to_string(step);
  if (s.house(house_id) == nullptr) return who + ": no such house in the scenario";
  if (step < 0 || step >= s.steps()) return who + ": step outside 0.." + std::to_string(s.steps() - 1);
  if (!std::isfinite(p_kw) || !std::isfinite(q_kvar)) return who + ": p_kw and q_kvar must be finite numbers";
  if (std::hypot(p_kw, q_kvar) > kMaxHouseKva)
    return who + ": " + std::to_string(std::hypot(p_kw, q_kvar)) + " kVA is more than a house service carries (" +
           std::to_string(kMaxHouseKva) + " kVA)";
  return {};
}

}  // namespace gei::gridsim
