#pragma once
// The outcome of an interlock check: whether grid_sim may carry out a command and, if
// not, a stable code (for CSV / summary counts) and a sentence saying why with numbers.
// Refusals are data, not errors: grid_sim records them and carries on.
#include <string>

namespace gei::interlocks {

enum class InterlockCode {
  kAccepted,
  kEswBothSidesEnergized,   // an ESW would tie two live sides without a synchronism check
  kSswFrequencyDifference,  // |f_a - f_b| beyond the synchronism limit
  kSswVoltageDifference,    // |V_a - V_b| beyond the synchronism limit
  kSswAngleNotReached,      // the slipping angle cannot come within the limit in the window
  kBlockWithoutSource,      // a block would be energized with no available source
  kGfmOverRating,           // a GFM asked beyond its per-phase apparent-power rating
  kInvalidRequest,          // non-finite or meaningless numbers in the request
};

struct InterlockDecision {
  InterlockCode code = InterlockCode::kAccepted;
  std::string reason;
  // SSW only: seconds into the window at which the synchronizer closes, and the angle
  // difference (degrees, wrapped to (-180, 180]) at that instant.
  double close_at_s = 0.0;
  double angle_at_close_deg = 0.0;
  // SSW with SyncLimits::assist_slip_hz: the frequency bias (Hz) side a needs during the
  // approach; 0 when the natural slip was used.
  double slip_bias_hz = 0.0;

  bool accepted() const { return code == InterlockCode::kAccepted; }
};

// Stable snake_case name: "accepted", "esw_both_sides_energized", ...
const char* toString(InterlockCode code);

}  // namespace gei::interlocks
