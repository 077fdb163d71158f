#pragma once
// Source interlocks: a block may be energized only if its island has a source, and a
// GFM may not be asked beyond its rating. Pure logic; the caller's topology says which
// sources an island holds.
#include <array>
#include <string>
#include <vector>

#include "grid_sim/interlocks/InterlockDecision.h"

namespace gei::interlocks {

// A source reachable from a block (a GFM or the TG) and whether it can carry load now
// (a GFM in service with energy above its minimum; the TG only once it has returned).
struct SourceAvailability {
  std::string name;
  bool available = false;
  std::string why_not;  // optional, e.g. "TG out until 11:45", "SoC at minimum"
};

// Refuses when none of `sources` (those in the island the block would join) is available.
InterlockDecision checkBlockEnergization(const std::string& block,
                                         const std::vector<SourceAvailability>& sources);

// Power_capacity_limit: on every phase, P_ph^2 + Q_ph^2 <= (S_rated / 3)^2. Per-phase
// request in kW / kvar (phases a, b, c).
InterlockDecision checkGfmRating(const std::string& gfm, const std::array<double, 3>& p_kw,
                                 const std::array<double, 3>& q_kvar, double s_rated_kva);
// The same for a balanced three-phase request given as totals.
InterlockDecision checkGfmRating(const std::string& gfm, double p_total_kw, double q_total_kvar,
                                 double s_rated_kva);

}  // namespace gei::interlocks
