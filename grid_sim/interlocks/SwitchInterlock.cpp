#include "grid_sim/interlocks/SwitchInterlock.h"

#include <cmath>
#include <cstdio>
#include <optional>

namespace gei::interlocks {
namespace {

std::string num(double x, int digits = 3) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

InterlockDecision refuse(InterlockCode code, std::string reason) {
  InterlockDecision d;
  d.code = code;
  d.reason = std::move(reason);
  return d;
}

InterlockDecision accept(std::string reason) {
  InterlockDecision d;
  d.reason = std::move(reason);
  return d;
}

bool finiteSide(const SideState& s) {
  return std::isfinite(s.f_hz) && std::isfinite(s.v_pu) && std::isfinite(s.angle_deg);
}

// One side live, one dead (or both dead): a close that energizes, or does nothing.
InterlockDecision energizingClose(const std::string& sw, const SideState& a, const SideState& b) {
  if (!a.energized && !b.energized) {
    return accept(sw + " closes between two de-energized sides " + a.name + " and " + b.name +
                  "; nothing is energized by it");
  }
  const SideState& live = a.energized ? a : b;
  const SideState& dead = a.energized ? b : a;
  return accept(sw + " energizes " + dead.name + " from " + live.name);
}

}  // namespace

double wrapAngleDeg(double a) {
  double w = std::fmod(a, 360.0);
  if (w <= -180.0) w += 360.0;
  if (w > 180.0) w -= 360.0;
  return w;
}

InterlockDecision checkEswClose(const std::string& sw, const SideState& a, const SideState& b) {
  if (a.energized && b.energized) {
    return refuse(InterlockCode::kEswBothSidesEnergized,
                  "ESW " + sw + " refused: both sides are energized (" + a.name + " and " + b.name +
                      "); an ESW has no synchronism check, tie live sides with an SSW");
  }
  return energizingClose("ESW " + sw, a, b);
}

namespace {

bool validLimits(const SyncLimits& lim) {
  return lim.frequency_hz > 0.0 && lim.voltage_pct > 0.0 && lim.angle_deg > 0.0 && lim.angle_deg < 180.0 &&
         lim.assist_slip_hz >= 0.0 && lim.assist_slip_hz < lim.frequency_hz;
}

// Limits are inclusive, with a margin for decimal values (59.7 - 59.4 > 0.3 in binary).
constexpr double kLimitMargin = 1e-9;

std::optional<InterlockDecision> voltageRefusal(const std::string& who, const SideState& a, const SideState& b,
                                                const SyncLimits& lim) {
  const double dv_pct = 100.0 * (a.v_pu - b.v_pu);
  if (std::abs(dv_pct) <= lim.voltage_pct + kLimitMargin) return std::nullopt;
  return refuse(InterlockCode::kSswVoltageDifference,
                who + " refused: voltage difference " + num(dv_pct, 2) + " % (" + a.name + " " + num(a.v_pu, 4) +
                    " pu, " + b.name + " " + num(b.v_pu, 4) + " pu) exceeds the limit " + num(lim.voltage_pct, 1) + " %");
}

InterlockDecision invalidLimits(const std::string& who) {
  return refuse(InterlockCode::kInvalidRequest,
                who +
                    " refused: synchronism limits must be positive (angle below 180 deg, "
                    "assist slip in [0, frequency limit)) and the window finite and >= 0");
}

}  // namespace

InterlockDecision checkSswCloseOver(const std::string& sw, const SideState& a, const SideState& b,
                                    const SideTrajectory& ta, const SideTrajectory& tb, const SyncLimits& lim) {
  const std::string who = "SSW " + sw;
  if (!validLimits(lim)) return invalidLimits(who);
  const size_t n = ta.t_s.size();
  if (n == 0 || tb.t_s.size() != n || ta.f_hz.size() != n || tb.f_hz.size() != n || ta.angle_deg.size() != n ||
      tb.angle_deg.size() != n) {
    return refuse(InterlockCode::kInvalidRequest,
                  who + " refused: the two sides' trajectories must be sampled at the same instants");
  }
  if (!a.energized || !b.energized) return energizingClose(who, a, b);
  if (!std::isfinite(a.v_pu) || !std::isfinite(b.v_pu)) {
    return refuse(InterlockCode::kInvalidRequest, who + " refused: a side's voltage is not finite");
  }
  constexpr double kMargin = 1e-9;
  const double dv_pct = 100.0 * (a.v_pu - b.v_pu);
  if (auto refused = voltageRefusal(who, a, b, lim)) return *refused;
  // The first sample inside the window; else the closest approach, to say why not.
  size_t best_f = 0, best_angle = 0;
  bool f_ever = false;
  auto slipAt = [&](size_t k) { return ta.f_hz[k] - tb.f_hz[k]; };
  auto angleAt = [&](size_t k) { return wrapAngleDeg(ta.angle_deg[k] - tb.angle_deg[k]); };
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(slipAt(k)) || !std::isfinite(angleAt(k))) {
      return refuse(InterlockCode::kInvalidRequest,
                    who + " refused: a side's frequency or angle is not finite at t = " + num(ta.t_s[k], 2) + " s");
    }
  }
  for (size_t k = 0; k < n; ++k) {
    const double df = slipAt(k);
    const double angle = angleAt(k);
    const bool f_ok = std::abs(df) <= lim.frequency_hz + kMargin;
    if (f_ok && std::abs(angle) <= lim.angle_deg + kMargin) {
      // Inside the window: the close waits while the angle still comes nearer to zero
      // (a synchronizer aims at phase coincidence; the window only permits), so it
      // closes at the first closest approach: the zero crossing, or at once when the
      // angle is not coming nearer.
      size_t c = k;
      while (c + 1 < n && std::abs(slipAt(c + 1)) <= lim.frequency_hz + kMargin &&
             std::abs(angleAt(c + 1)) < std::abs(angleAt(c)))
        ++c;
      InterlockDecision d = accept(who + " synchronized close after " + num(ta.t_s[c], 2) + " s (in the window from " +
                                   num(ta.t_s[k], 2) + " s): slip " + num(slipAt(c), 4) + " Hz, angle " +
                                   num(angleAt(c), 2) + " deg, voltage difference " + num(dv_pct, 2) + " %");
      d.close_at_s = ta.t_s[c];
      d.angle_at_close_deg = angleAt(c);
      return d;
    }
    if (std::abs(df) < std::abs(ta.f_hz[best_f] - tb.f_hz[best_f])) best_f = k;
    if (f_ok) {
      const double best = wrapAngleDeg(ta.angle_deg[best_angle] - tb.angle_deg[best_angle]);
      if (!f_ever || std::abs(angle) < std::abs(best)) best_angle = k;
      f_ever = true;
    }
  }
  const std::string window = num(ta.t_s.back() - ta.t_s.front(), 1) + " s window";
  if (!f_ever) {
    const double df = ta.f_hz[best_f] - tb.f_hz[best_f];
    return refuse(InterlockCode::kSswFrequencyDifference,
                  who + " refused: frequency difference above the limit " + num(lim.frequency_hz) + " Hz over the whole " +
                      window + " (closest " + num(df) + " Hz at t = " + num(ta.t_s[best_f], 1) + " s, " + a.name +
                      " " + num(ta.f_hz[best_f]) + " Hz, " + b.name + " " + num(tb.f_hz[best_f]) + " Hz)");
  }
  const double angle = wrapAngleDeg(ta.angle_deg[best_angle] - tb.angle_deg[best_angle]);
  return refuse(InterlockCode::kSswAngleNotReached,
                who + " refused: angle difference outside the limit " + num(lim.angle_deg, 1) + " deg over the whole " +
                    window + " while the frequencies were within the limit (closest " + num(angle, 2) +
                    " deg at t = " + num(ta.t_s[best_angle], 1) + " s)");
}

InterlockDecision checkSswClose(const std::string& sw, const SideState& a, const SideState& b,
                                const SyncLimits& lim, double window_s) {
  const std::string who = "SSW " + sw;
  if (!(std::isfinite(window_s) && window_s >= 0.0) || !validLimits(lim)) return invalidLimits(who);
  if (!a.energized || !b.energized) return energizingClose(who, a, b);
  if (!finiteSide(a) || !finiteSide(b)) {
    return refuse(InterlockCode::kInvalidRequest,
                  who + " refused: a side's frequency, voltage or angle is not finite");
  }

  // Limits are inclusive, with a margin for decimal values (59.7 - 59.4 > 0.3 in binary).
  constexpr double kMargin = 1e-9;
  const double df_hz = a.f_hz - b.f_hz;
  if (std::abs(df_hz) > lim.frequency_hz + kMargin) {
    return refuse(InterlockCode::kSswFrequencyDifference,
                  who + " refused: frequency difference " + num(df_hz) + " Hz (" + a.name + " " +
                      num(a.f_hz) + " Hz, " + b.name + " " + num(b.f_hz) +
                      " Hz) exceeds the limit " + num(lim.frequency_hz) + " Hz");
  }
  if (auto refused = voltageRefusal(who, a, b, lim)) return *refused;

  // The angle difference theta(t) = theta0 + slip t, slip = 360 df deg/s.
  const double theta0 = wrapAngleDeg(a.angle_deg - b.angle_deg);
  const double limit = lim.angle_deg;
  double slip = 360.0 * df_hz;
  // Distance (deg) the angle must travel upwards / downwards to reach the window.
  auto travelUp = [&] { return theta0 < -limit ? -limit - theta0 : 360.0 - limit - theta0; };
  auto travelDown = [&] { return theta0 > limit ? theta0 - limit : theta0 + 360.0 - limit; };
  double bias_hz = 0.0;
  if (std::abs(theta0) > limit + kMargin && std::abs(df_hz) < lim.assist_slip_hz) {
    const double target_hz = travelUp() <= travelDown() ? lim.assist_slip_hz : -lim.assist_slip_hz;
    bias_hz = target_hz - df_hz;
    slip = 360.0 * target_hz;
  }
  InterlockDecision d;
  if (std::abs(theta0) <= limit + kMargin) {
    // Within the window already: at the zero crossing if the angle comes nearer to it
    // (the window's end at the latest), else at once.
    const bool nearing = slip * theta0 < 0.0;
    const double t_close = nearing ? std::min(std::abs(theta0) / std::abs(slip), window_s) : 0.0;
    const double at_close = theta0 + slip * t_close;
    d = accept(who + " synchronized close " + (t_close > 0.0 ? "after " + num(t_close, 2) + " s" : "at once") +
               ": angle difference " + num(theta0, 2) + " deg within " + num(limit, 1) + " deg, " + num(at_close, 2) +
               " deg at the close");
    d.close_at_s = t_close;
    d.angle_at_close_deg = at_close;
    return d;
  }
  if (slip == 0.0) {
    return refuse(InterlockCode::kSswAngleNotReached,
                  who + " refused: angle difference " + num(theta0, 2) + " deg outside the limit " +
                      num(limit, 1) +
                      " deg and the sides do not slip (equal frequencies), so it never closes");
  }
  const double travel = slip > 0.0 ? travelUp() : travelDown();
  const double t_edge = travel / std::abs(slip);
  if (t_edge > window_s) {
    return refuse(InterlockCode::kSswAngleNotReached,
                  who + " refused: angle difference " + num(theta0, 2) + " deg slipping at " +
                      num(slip, 4) + " deg/s reaches the limit " + num(limit, 1) +
                      " deg only after " + num(t_edge, 1) + " s, beyond the " + num(window_s, 1) +
                      " s window");
  }
  // Into the window at t_edge, then on to the zero crossing (the window's end at the latest).
  const double t_close = std::min(t_edge + limit / std::abs(slip), window_s);
  const double entry = slip > 0.0 ? -limit : limit;
  d = accept(who + " synchronized close after " + num(t_close, 2) + " s (in the window from " + num(t_edge, 2) +
             " s; angle " + num(theta0, 2) + " deg slipping at " + num(slip, 4) + " deg/s" +
             (bias_hz != 0.0 ? ", " + a.name + " biased by " + num(bias_hz, 4) + " Hz)" : ")"));
  d.close_at_s = t_close;
  d.slip_bias_hz = bias_hz;
  d.angle_at_close_deg = entry + slip * (t_close - t_edge);
  return d;
}

}  // namespace gei::interlocks
