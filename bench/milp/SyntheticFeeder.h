#pragma once
// A synthetic IEEE-123-sized black-start instance for the benchmark: the paper's
// 11 blocks plus the two GFM blocks and the TG block, its 14 switches (12 ESW,
// SSWs S7 and S14), 2 GFM-BESS of 24.5 kVA, 8 PVs with the paper's sizes, 85
// houses and ~120 three- and single-phase lines with plausible impedances. Not
// the real feeder (that comes from gei_lindist), but the same sizes.
#include <cstdint>

#include "utility_controller/milp/BlackStartInput.h"
#include "utility_controller/milp/BlackStartPlan.h"

namespace gei::milp::bench {

// gei_fraction in [0, 1]; t0_s the first interval's start (09:00 in the paper);
// tg_back_s when the TG returns (11:45).
BlackStartInput syntheticFeeder(double gei_fraction, std::uint32_t seed, SimSeconds t0_s, SimSeconds tg_back_s);

// The next step's input after applying `plan`'s first interval (what the
// simulator would report if it followed the plan exactly).
BlackStartInput advance(const BlackStartInput& in, const BlackStartPlan& plan, SimSeconds tg_back_s);

}  // namespace gei::milp::bench
