#pragma once
// Grid-following PV output from the scenario's irradiance.
#include <algorithm>

#include "common/scenario/Scenario.h"

namespace gei::physics {

// Available PV power: rated power scaled by GHI / 1000 W/m2 (STC), capped at rated.
inline double pvAvailableKw(const scenario::PvSpec& pv, double ghi_w_m2) {
  return std::clamp(ghi_w_m2 / 1000.0, 0.0, 1.0) * pv.p_rated_kw;
}

}  // namespace gei::physics
