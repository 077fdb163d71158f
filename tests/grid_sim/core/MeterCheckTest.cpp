#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/scenario/ScenarioLoader.h"
#include "grid_sim/core/MeterCheck.h"

namespace gei::gridsim {
namespace {

TEST(gridsim_MeterCheck, AcceptsRealReadingsAndNamesWhatIsWrong) {
  const auto s = scenario::loadScenario("tests/data/scenarios/five_houses.yaml");
  const int id = s.houses.front().id;
  EXPECT_EQ(meterReadingProblem(s, id, 0, 4.2, 0.0), "");
  EXPECT_EQ(meterReadingProblem(s, id, 0, -6.0, 1.0), "");  // exporting is fine
  EXPECT_NE(meterReadingProblem(s, 99999, 0, 1.0, 0.0).find("no such house"), std::string::npos);
  EXPECT_NE(meterReadingProblem(s, id, s.steps(), 1.0, 0.0).find("step outside"), std::string::npos);
  EXPECT_NE(meterReadingProblem(s, id, -1, 1.0, 0.0).find("step outside"), std::string::npos);
  EXPECT_NE(meterReadingProblem(s, id, 0, std::nan(""), 0.0).find("finite"), std::string::npos);
  EXPECT_NE(meterReadingProblem(s, id, 0, 1.0, std::numeric_limits<double>::infinity()).find("finite"),
            std::string::npos);
  const std::string big = meterReadingProblem(s, id, 0, 1e6, 0.0);
  EXPECT_NE(big.find("more than a house service"), std::string::npos) << big;
  EXPECT_NE(big.find("house " + std::to_string(id)), std::string::npos) << big;
}

}  // namespace
}  // namespace gei::gridsim
