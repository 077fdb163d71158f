#pragma once
// Fixed regulator taps from a CSV file "transformer,tap_pu" (header required).
// A tap is the per-unit ratio of the regulated winding (winding 2):
// 1 + 0.00625 * step for the IEEE 123 regulators.
#include <filesystem>
#include <string>
#include <vector>

#include "common/feeder/FeederModel.h"

namespace gei::feeder {

struct TapSetting {
  std::string transformer;
  double tap_pu = 1.0;
  int line = 0;  // line in the CSV, for messages
};

std::vector<TapSetting> readTapsCsv(const std::filesystem::path& file);

// Sets winding 2's tap of each named transformer; an unknown name is an
// InputError naming `file_for_errors` and the CSV line.
void applyTaps(FeederModel& m, const std::vector<TapSetting>& taps, const std::string& file_for_errors);

}  // namespace gei::feeder
