#include "grid_sim/interlocks/SourceInterlock.h"

#include <cmath>
#include <cstdio>

namespace gei::interlocks {
namespace {

std::string num(double x) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f", x);
  return buf;
}

}  // namespace

InterlockDecision checkBlockEnergization(const std::string& block,
                                         const std::vector<SourceAvailability>& sources) {
  InterlockDecision d;
  std::string unavailable;
  for (const auto& s : sources) {
    if (s.available) {
      d.reason = "block " + block + " energized from " + s.name;
      return d;
    }
    unavailable += (unavailable.empty() ? "" : ", ") + s.name +
                   (s.why_not.empty() ? "" : " (" + s.why_not + ")");
  }
  d.code = InterlockCode::kBlockWithoutSource;
  d.reason =
      "block " + block + " refused: its island has no available source" +
      (unavailable.empty() ? std::string(" (none connected)") : "; unavailable: " + unavailable);
  return d;
}

InterlockDecision checkGfmRating(const std::string& gfm, const std::array<double, 3>& p_kw,
                                 const std::array<double, 3>& q_kvar, double s_rated_kva) {
  InterlockDecision d;
  if (!(std::isfinite(s_rated_kva) && s_rated_kva > 0.0)) {
    d.code = InterlockCode::kInvalidRequest;
    d.reason = "GFM " + gfm + " refused: rating must be a positive number of kVA";
    return d;
  }
  const double limit_kva = s_rated_kva / 3.0;
  static constexpr const char* kPhase[3] = {"a", "b", "c"};
  for (int ph = 0; ph < 3; ++ph) {
    const double p = p_kw[static_cast<size_t>(ph)], q = q_kvar[static_cast<size_t>(ph)];
    if (!std::isfinite(p) || !std::isfinite(q)) {
      d.code = InterlockCode::kInvalidRequest;
      d.reason = "GFM " + gfm + " refused: non-finite request on phase " + kPhase[ph];
      return d;
    }
    const double s = std::hypot(p, q);
    // A relative 1e-9 margin so that a request of exactly the rating passes.
    if (s > limit_kva * (1.0 + 1e-9)) {
      d.code = InterlockCode::kGfmOverRating;
      d.reason = "GFM " + gfm + " refused: phase " + kPhase[ph] + " asked " + num(s) + " kVA (" +
                 num(p) + " kW, " + num(q) + " kvar), above its per-phase rating " +
                 num(limit_kva) + " kVA (" + num(s_rated_kva) + " kVA / 3)";
      return d;
    }
  }
  d.reason = "GFM " + gfm + " within its rating";
  return d;
}

InterlockDecision checkGfmRating(const std::string& gfm, double p_total_kw, double q_total_kvar,
                                 double s_rated_kva) {
  const double p = p_total_kw / 3.0, q = q_total_kvar / 3.0;
  return checkGfmRating(gfm, {p, p, p}, {q, q, q}, s_rated_kva);
}

}  // namespace gei::interlocks
