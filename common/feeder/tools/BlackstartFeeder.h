#pragma once
// The paper's modifications of the IEEE 123 feeder (DESIGN.md, "The modified
// IEEE 123-bus case"), applied to the model read from the OpenDSS files.
#include "common/feeder/FeederModel.h"

namespace gei::feeder::tools {

// L81 and L89 as Kersting's distance-to-source column implies (475 ft and
// 225 ft instead of the OpenDSS files' 175 ft and 250 ft).
void correctKerstingLengths(FeederModel& m);

// 14 switches S1..S14, BESS buses 51r/89r, tie 54-94 open, TG behind S14.
FeederModel makeBlackstartFeeder(const FeederModel& ieee123);

}  // namespace gei::feeder::tools
