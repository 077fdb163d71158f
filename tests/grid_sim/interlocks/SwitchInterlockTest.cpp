// ESW and SSW interlocks: one test per refusal and per acceptance, and the synchronizer's
// closing instant against a brute-force scan of the slipping angle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "grid_sim/interlocks/SwitchInterlock.h"

namespace gei::interlocks {
namespace {

SideState live(const std::string& name, double f_hz = 60.0, double v_pu = 1.0,
               double angle_deg = 0.0) {
  return SideState{name, true, f_hz, v_pu, angle_deg};
}
SideState dead(const std::string& name) { return SideState{name, false, 0.0, 0.0, 0.0}; }

bool mentions(const InterlockDecision& d, const std::string& what) {
  return d.reason.find(what) != std::string::npos;
}

const SyncLimits kIeee1547;  // 0.3 Hz, 10 %, 20 deg

TEST(interlocks_Esw, RefusesClosingOntoTwoEnergizedSides) {
  const auto d = checkEswClose("S1", live("B1"), live("B2"));
  EXPECT_FALSE(d.accepted());
  EXPECT_EQ(d.code, InterlockCode::kEswBothSidesEnergized);
  EXPECT_TRUE(mentions(d, "S1") && mentions(d, "B1") && mentions(d, "B2"));
}

TEST(interlocks_Esw, AcceptsEnergizingADeadSide) {
  for (const auto& d : {checkEswClose("S5", live("51r"), dead("B4")),
                        checkEswClose("S5", dead("B4"), live("51r"))}) {
    EXPECT_TRUE(d.accepted());
    EXPECT_TRUE(mentions(d, "energizes B4 from 51r")) << d.reason;
  }
}

TEST(interlocks_Esw, AcceptsClosingBetweenTwoDeadSides) {
  const auto d = checkEswClose("S3", dead("B2"), dead("B3"));
  EXPECT_TRUE(d.accepted());
  EXPECT_TRUE(mentions(d, "nothing is energized"));
}

TEST(interlocks_Ssw, RefusesFrequencyDifference) {
  const auto d = checkSswClose("S7", live("B1", 59.60), live("B6", 59.95), kIeee1547, 900);
  EXPECT_EQ(d.code, InterlockCode::kSswFrequencyDifference);
  EXPECT_TRUE(mentions(d, "-0.350 Hz")) << d.reason;
}

TEST(interlocks_Ssw, AcceptsFrequencyDifferenceAtTheLimit) {
  const auto d = checkSswClose("S7", live("B1", 59.7), live("B6", 59.4), kIeee1547, 900);
  EXPECT_TRUE(d.accepted()) << d.reason;
}

TEST(interlocks_Ssw, RefusesVoltageDifference) {
  const auto d = checkSswClose("S7", live("B1", 60, 1.00), live("B6", 60, 0.89), kIeee1547, 900);
  EXPECT_EQ(d.code, InterlockCode::kSswVoltageDifference);
  EXPECT_TRUE(mentions(d, "11.00 %")) << d.reason;
  EXPECT_TRUE(
      checkSswClose("S7", live("B1", 60, 1.00), live("B6", 60, 0.91), kIeee1547, 900).accepted());
}

TEST(interlocks_Ssw, InsideTheWindowWaitsForThePhaseCoincidence) {
  // B1 0.1 Hz slower than the TG: 15 deg falling at 36 deg/s crosses zero after 15 / 36 s.
  const auto d =
      checkSswClose("S14", live("B1", 59.9, 1, 15), live("TG", 60, 1, 0), kIeee1547, 900);
  EXPECT_TRUE(d.accepted());
  EXPECT_NEAR(d.close_at_s, 15.0 / 36.0, 1e-12);
  EXPECT_NEAR(d.angle_at_close_deg, 0.0, 1e-9);
  // Moving away from zero, or not slipping: at once. Angles wrap: 350 deg against 0 is -10.
  const auto away = checkSswClose("S14", live("B1", 59.9, 1, -15), live("TG", 60, 1, 0), kIeee1547, 900);
  EXPECT_EQ(away.close_at_s, 0.0);
  EXPECT_DOUBLE_EQ(away.angle_at_close_deg, -15.0);
  const auto w = checkSswClose("S14", live("B1", 60, 1, 350), live("TG", 60, 1, 0), kIeee1547, 1);
  EXPECT_TRUE(w.accepted());
  EXPECT_EQ(w.close_at_s, 0.0);
  EXPECT_NEAR(w.angle_at_close_deg, -10.0, 1e-12);
  // The window's end comes first: closes there, as near zero as it got.
  const auto late = checkSswClose("S14", live("B1", 59.9, 1, 15), live("TG", 60, 1, 0), kIeee1547, 0.25);
  EXPECT_EQ(late.close_at_s, 0.25);
  EXPECT_NEAR(late.angle_at_close_deg, 15.0 - 36.0 * 0.25, 1e-9);
}

TEST(interlocks_Ssw, ASlippingAngleEntersTheWindowAndClosesAtZero) {
  // B1 slower than B6 by 0.01 Hz: angle falls at 3.6 deg/s from 50 deg, entering the
  // window (20 deg) after 30 / 3.6 s and crossing zero after 50 / 3.6 s.
  const auto d = checkSswClose("S7", live("B1", 59.80, 1, 50), live("B6", 59.81), kIeee1547, 900);
  ASSERT_TRUE(d.accepted()) << d.reason;
  EXPECT_NEAR(d.close_at_s, 50.0 / 3.6, 1e-9);
  EXPECT_NEAR(d.angle_at_close_deg, 0.0, 1e-9);
  // B1 faster: the angle rises from 50 deg through 180 and wraps to zero after 310 deg.
  const auto u = checkSswClose("S7", live("B1", 59.81, 1, 50), live("B6", 59.80), kIeee1547, 900);
  ASSERT_TRUE(u.accepted());
  EXPECT_NEAR(u.close_at_s, 310.0 / 3.6, 1e-9);
  EXPECT_NEAR(u.angle_at_close_deg, 0.0, 1e-9);
}

TEST(interlocks_Ssw, RefusesWithZeroSlipAndAngleOutside) {
  const auto d = checkSswClose("S7", live("B1", 59.8, 1, 45), live("B6", 59.8), kIeee1547, 900);
  EXPECT_EQ(d.code, InterlockCode::kSswAngleNotReached);
  EXPECT_TRUE(mentions(d, "do not slip")) << d.reason;
}

TEST(interlocks_Ssw, RefusesWhenAngleNotReachedWithinWindow) {
  // 8.33 s needed, 5 s allowed.
  const auto d = checkSswClose("S7", live("B1", 59.80, 1, 50), live("B6", 59.81), kIeee1547, 5.0);
  EXPECT_EQ(d.code, InterlockCode::kSswAngleNotReached);
  EXPECT_TRUE(mentions(d, "8.3 s")) << d.reason;
}

TEST(interlocks_Ssw, AcceptsDeadSideAsEnergizingClose) {
  const auto d = checkSswClose("S7", live("B1", 59.5), dead("B6"), kIeee1547, 900);
  EXPECT_TRUE(d.accepted());
  EXPECT_TRUE(mentions(d, "energizes B6 from B1"));
}

TEST(interlocks_Ssw, RefusesInvalidRequest) {
  EXPECT_EQ(checkSswClose("S7", live("B1", NAN), live("B6"), kIeee1547, 900).code,
            InterlockCode::kInvalidRequest);
  EXPECT_EQ(checkSswClose("S7", live("B1"), live("B6"), kIeee1547, -1).code,
            InterlockCode::kInvalidRequest);
  SyncLimits bad;
  bad.angle_deg = 0;
  EXPECT_EQ(checkSswClose("S7", live("B1"), live("B6"), bad, 900).code,
            InterlockCode::kInvalidRequest);
}

TEST(interlocks_Ssw, AssistSlipClosesWhereThePlainCheckRefuses) {
  SyncLimits lim;
  lim.assist_slip_hz = 0.05;  // 18 deg/s
  // Zero natural slip, angle 45 deg: shorter way is down (25 deg) -> side a biased -0.05 Hz.
  const auto d = checkSswClose("S7", live("B1", 59.8, 1, 45), live("B6", 59.8), lim, 900);
  ASSERT_TRUE(d.accepted()) << d.reason;
  EXPECT_NEAR(d.slip_bias_hz, -0.05, 1e-12);
  EXPECT_NEAR(d.close_at_s, 45.0 / 18.0, 1e-9);
  EXPECT_NEAR(d.angle_at_close_deg, 0.0, 1e-9);
  // Angle -170 deg: upwards needs 150 deg, downwards 170 -> biased up from a 0.01 Hz slip.
  const auto u = checkSswClose("S7", live("B1", 59.79, 1, -170), live("B6", 59.8), lim, 900);
  ASSERT_TRUE(u.accepted()) << u.reason;
  EXPECT_NEAR(u.slip_bias_hz, 0.06, 1e-9);
  EXPECT_NEAR(u.close_at_s, 170.0 / 18.0, 1e-9);
  // A natural slip faster than the assist is used as it is.
  const auto n = checkSswClose("S7", live("B1", 59.9, 1, 45), live("B6", 59.8), lim, 900);
  EXPECT_EQ(n.slip_bias_hz, 0.0);
  EXPECT_NEAR(n.close_at_s, 315.0 / 36.0, 1e-9);
  // An assist at or above the frequency limit is invalid.
  lim.assist_slip_hz = 0.3;
  EXPECT_EQ(checkSswClose("S7", live("B1"), live("B6"), lim, 900).code,
            InterlockCode::kInvalidRequest);
}

// The closing instant is the first instant at which |wrapped angle| <= limit and no
// longer falling, by a brute-force scan; the close is at the zero crossing, or at once.
TEST(interlocks_Ssw, CloseInstantMatchesBruteForceScan) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-540, 540), df(-0.3, 0.3);
  const double window = 60.0, step = 1e-4;
  int at_zero = 0;
  for (int n = 0; n < 200; ++n) {
    const double a0 = angle(rng), f_diff = df(rng);
    const auto d = checkSswClose("S7", live("A", 60 + f_diff, 1, a0), live("B"), kIeee1547, window);
    auto theta = [&](double t) { return std::abs(wrapAngleDeg(a0 + 360 * f_diff * t)); };
    double t_scan = -1;
    for (double t = 0; t <= window; t += step) {
      if (theta(t) <= 20.0 && (theta(t + step) >= theta(t) || t + step > window)) {
        t_scan = t;
        break;
      }
    }
    if (t_scan < 0) {
      EXPECT_EQ(d.code, InterlockCode::kSswAngleNotReached) << a0 << " " << f_diff;
    } else {
      ASSERT_TRUE(d.accepted()) << a0 << " " << f_diff << ": " << d.reason;
      EXPECT_NEAR(d.close_at_s, t_scan, step * 1.01) << a0 << " " << f_diff;
      EXPECT_LE(std::abs(d.angle_at_close_deg), 20.0 + 1e-9);
      if (d.close_at_s > 0 && d.close_at_s < window) {
        EXPECT_NEAR(d.angle_at_close_deg, 0.0, 1e-6) << a0 << " " << f_diff;
        ++at_zero;
      }
    }
  }
  EXPECT_GT(at_zero, 100);
}

// The synchronizer on sampled trajectories closes at the sample nearest zero.
TEST(interlocks_Ssw, OverTrajectoriesClosesAtTheSampleNearestZero) {
  SideTrajectory a, b;
  for (int k = 0; k <= 1000; ++k) {  // 10 s, 10 ms samples; a slips 0.1 Hz above b from -30 deg
    const double t = 0.01 * k;
    a.t_s.push_back(t);
    b.t_s.push_back(t);
    a.f_hz.push_back(60.1);
    b.f_hz.push_back(60.0);
    a.angle_deg.push_back(-30.0 + 36.0 * t);
    b.angle_deg.push_back(0.0);
  }
  const auto d = checkSswCloseOver("S7", live("A"), live("B"), a, b, kIeee1547);
  ASSERT_TRUE(d.accepted()) << d.reason;
  EXPECT_NEAR(d.close_at_s, 30.0 / 36.0, 0.0051);
  EXPECT_LE(std::abs(d.angle_at_close_deg), 0.18 + 1e-9);
  EXPECT_TRUE(mentions(d, "in the window from 0.28 s")) << d.reason;
  // Slip beyond the limit from the crossing on: it closes where the slip was still in.
  for (size_t k = 80; k < a.f_hz.size(); ++k) a.f_hz[k] = 60.4;
  const auto cut = checkSswCloseOver("S7", live("A"), live("B"), a, b, kIeee1547);
  ASSERT_TRUE(cut.accepted()) << cut.reason;
  EXPECT_NEAR(cut.close_at_s, 0.79, 1e-9);
}

TEST(interlocks_Codes, NamesAreDistinct) {
  std::set<std::string> names;
  for (auto c : {InterlockCode::kAccepted, InterlockCode::kEswBothSidesEnergized,
                 InterlockCode::kSswFrequencyDifference, InterlockCode::kSswVoltageDifference,
                 InterlockCode::kSswAngleNotReached, InterlockCode::kBlockWithoutSource,
                 InterlockCode::kGfmOverRating, InterlockCode::kInvalidRequest}) {
    names.insert(toString(c));
  }
  EXPECT_EQ(names.size(), 8u);
  EXPECT_STREQ(toString(InterlockCode::kSswAngleNotReached), "ssw_angle_not_reached");
}

}  // namespace
}  // namespace gei::interlocks
