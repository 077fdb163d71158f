// A house rejects a dispatch of the wrong length or with NaN before it reaches its model.
#include <gtest/gtest.h>

#include <cmath>

#include "gei_agent/agent/AgentApp.h"

using gei::agent::checkDispatch;

TEST(agent_CheckDispatch, AcceptsTheHorizonsLength) { EXPECT_EQ(checkDispatch(std::vector<double>(12, 0.5), 12), ""); }

TEST(agent_CheckDispatch, RejectsWrongLengthAndNan) {
  EXPECT_NE(checkDispatch(std::vector<double>(11, 0.5), 12).find("wrong length 11 (expected 12)"), std::string::npos);
  std::vector<double> p(12, 0.5);
  p[0] = std::nan("");
  EXPECT_NE(checkDispatch(p, 12).find("non-finite value at interval 1"), std::string::npos);
  p[0] = INFINITY;
  EXPECT_NE(checkDispatch(p, 12).find("non-finite"), std::string::npos);
}
