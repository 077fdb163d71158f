// The utility rejects bad FlexibilityRange messages (Fast DDS does not enforce the IDL's
// sequence bounds at write, so the receiver checks lengths itself).
#include <gtest/gtest.h>

#include <cmath>

#include "common/scenario/ScenarioLoader.h"
#include "utility_controller/app/ControllerApp.h"

using gei::controller::checkRange;

TEST(controller_CheckRange, AcceptsAWellFormedRange) {
  const auto s = gei::scenario::loadScenario("data/scenarios/ieee123_blackstart.yaml");
  EXPECT_EQ(checkRange(s, 38, std::vector<double>(12, 1.0), std::vector<double>(12, 2.0)), "");
}

TEST(controller_CheckRange, RejectsUnknownHouseWrongLengthNanAndSwappedBounds) {
  const auto s = gei::scenario::loadScenario("data/scenarios/ieee123_blackstart.yaml");
  const std::vector<double> lo(12, 1.0), up(12, 2.0);
  EXPECT_NE(checkRange(s, 3, lo, up).find("unknown house id 3"), std::string::npos);  // bus 3 has no load
  EXPECT_NE(checkRange(s, 38, std::vector<double>(49, 1.0), std::vector<double>(49, 2.0)).find("wrong horizon length"),
            std::string::npos);
  EXPECT_NE(checkRange(s, 38, std::vector<double>(11, 1.0), up).find("wrong horizon length"), std::string::npos);
  auto nan = lo;
  nan[4] = std::nan("");
  EXPECT_NE(checkRange(s, 38, nan, up).find("non-finite value at interval 5"), std::string::npos);
  EXPECT_NE(checkRange(s, 38, up, lo).find("lower above upper"), std::string::npos);
}
