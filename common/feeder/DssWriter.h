#pragma once
// Writes a FeederModel back as one flat OpenDSS file (no Redirect), which
// loadDss reads back into the same model.
#include <ostream>
#include <string>

#include "common/feeder/FeederModel.h"

namespace gei::feeder {

// `header` lines are written as '!' comments first. When `coords_file` is not
// empty a "Buscoords <coords_file>" command is appended (relative to the DSS file).
void writeDss(const FeederModel& m, std::ostream& out, const std::string& header,
              const std::string& coords_file);

// "bus x y" per bus that has coordinates, in the format Buscoords reads.
void writeBusCoords(const FeederModel& m, std::ostream& out);

}  // namespace gei::feeder
