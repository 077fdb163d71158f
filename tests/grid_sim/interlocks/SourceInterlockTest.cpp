// Block-without-source and GFM-rating interlocks.
#include <gtest/gtest.h>

#include <cmath>

#include "grid_sim/interlocks/SourceInterlock.h"

namespace gei::interlocks {
namespace {

TEST(interlocks_Block, RefusesWithNoSourceConnected) {
  const auto d = checkBlockEnergization("B5", {});
  EXPECT_EQ(d.code, InterlockCode::kBlockWithoutSource);
  EXPECT_NE(d.reason.find("B5"), std::string::npos);
  EXPECT_NE(d.reason.find("none connected"), std::string::npos);
}

TEST(interlocks_Block, RefusesWhenNoSourceIsAvailable) {
  const auto d = checkBlockEnergization(
      "B1", {{"TG", false, "TG out until 11:45"}, {"BESS1", false, "SoC at minimum"}});
  EXPECT_EQ(d.code, InterlockCode::kBlockWithoutSource);
  EXPECT_NE(d.reason.find("TG (TG out until 11:45)"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("BESS1 (SoC at minimum)"), std::string::npos) << d.reason;
}

TEST(interlocks_Block, AcceptsWithAnAvailableSource) {
  const auto d = checkBlockEnergization("B4", {{"TG", false, ""}, {"BESS1", true, ""}});
  EXPECT_TRUE(d.accepted());
  EXPECT_NE(d.reason.find("BESS1"), std::string::npos);
}

TEST(interlocks_Rating, AcceptsWithinAndAtRating) {
  EXPECT_TRUE(checkGfmRating("BESS1", 20.0, 8.0, 24.5).accepted());
  EXPECT_TRUE(checkGfmRating("BESS1", 24.5, 0.0, 24.5).accepted());  // exactly the rating
  // 3-4-5 triangle per phase: 4.9 kW, 3.675 kvar -> 6.125 kVA < 8.167 kVA.
  EXPECT_TRUE(checkGfmRating("BESS1", {4.9, 4.9, 4.9}, {3.675, 3.675, 3.675}, 24.5).accepted());
}

TEST(interlocks_Rating, RefusesBalancedRequestBeyondRating) {
  // 22 kW and 12 kvar: 25.06 kVA total, 8.35 kVA per phase > 8.167.
  const auto d = checkGfmRating("BESS2", 22.0, 12.0, 24.5);
  EXPECT_EQ(d.code, InterlockCode::kGfmOverRating);
  EXPECT_NE(d.reason.find("8.167 kVA"), std::string::npos) << d.reason;
}

TEST(interlocks_Rating, RefusesOnePhaseBeyondRatingThoughTotalFits) {
  // 21 kW in total, but 9 kW on phase b.
  const auto d = checkGfmRating("BESS1", {6.0, 9.0, 6.0}, {0.0, 0.0, 0.0}, 24.5);
  EXPECT_EQ(d.code, InterlockCode::kGfmOverRating);
  EXPECT_NE(d.reason.find("phase b"), std::string::npos) << d.reason;
}

TEST(interlocks_Rating, RefusesInvalidRequest) {
  EXPECT_EQ(checkGfmRating("BESS1", NAN, 0.0, 24.5).code, InterlockCode::kInvalidRequest);
  EXPECT_EQ(checkGfmRating("BESS1", 1.0, 0.0, 0.0).code, InterlockCode::kInvalidRequest);
}

}  // namespace
}  // namespace gei::interlocks
