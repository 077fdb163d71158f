#include "grid_sim/interlocks/InterlockDecision.h"

namespace gei::interlocks {

const char* toString(InterlockCode code) {
  switch (code) {
    case InterlockCode::kAccepted:
      return "accepted";
    case InterlockCode::kEswBothSidesEnergized:
      return "esw_both_sides_energized";
    case InterlockCode::kSswFrequencyDifference:
      return "ssw_frequency_difference";
    case InterlockCode::kSswVoltageDifference:
      return "ssw_voltage_difference";
    case InterlockCode::kSswAngleNotReached:
      return "ssw_angle_not_reached";
    case InterlockCode::kBlockWithoutSource:
      return "block_without_source";
    case InterlockCode::kGfmOverRating:
      return "gfm_over_rating";
    case InterlockCode::kInvalidRequest:
      return "invalid_request";
  }
  return "unknown";
}

}  // namespace gei::interlocks
