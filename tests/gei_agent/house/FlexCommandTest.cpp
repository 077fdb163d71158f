// The offline `flex` command end to end through CLI11, as the agent's main calls it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "common/core/ExitCode.h"
#include "gei_agent/house/FlexCommand.h"
#include "gei_agent/house/HouseParams.h"

using namespace gei::house;

namespace {
int runCli(std::vector<std::string> args) {
  CLI::App app{"test"};
  int exit_code = -1;
  addFlexCommand(app, exit_code);
  std::vector<const char*> argv{"gei_agent"};
  for (auto& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return gei::kExitBadInput;
  }
  return exit_code;
}
}  // namespace

TEST(house_flex, WritesRangeAndOperationPlan) {
  const std::string house = "/tmp/house_flex_test_house.json", out = "/tmp/house_flex_test_out.json";
  saveHouseParams(drawHouseParams(3, 38), house);
  ASSERT_EQ(runCli({"flex", "--house", house, "--at", "10:00", "--out", out, "--dispatch", "mid"}), gei::kExitOk);
  std::ifstream in(out);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["house_id"], 38);
  EXPECT_EQ(j["time"], "10:00");
  const auto lower = j["range"]["lower_kw"].get<std::vector<double>>();
  const auto upper = j["range"]["upper_kw"].get<std::vector<double>>();
  const auto plan = j["operation"]["plan"]["net_kw"].get<std::vector<double>>();
  ASSERT_EQ(lower.size(), 12u);
  ASSERT_EQ(plan.size(), 12u);
  EXPECT_EQ(j["range"]["source"], "solved");
  EXPECT_EQ(j["operation"]["mode"], "track");
  for (std::size_t k = 0; k < 12; ++k) {
    EXPECT_LE(lower[k], upper[k]);
    EXPECT_NEAR(plan[k], 0.5 * (lower[k] + upper[k]), 0.01 * (upper[k] - lower[k]));
  }
  EXPECT_TRUE(std::isfinite(j["meter"]["p_kw"].get<double>()));
  std::remove(out.c_str());
  std::remove(house.c_str());
}

TEST(house_flex, DrawnHouseMatchesSavedFile) {
  const std::string saved = "/tmp/house_flex_saved.json", out = "/tmp/house_flex_drawn_out.json";
  ASSERT_EQ(runCli({"flex", "--draw-id", "52", "--seed", "9", "--save-house", saved, "--at", "09:00", "--out", out}),
            gei::kExitOk);
  EXPECT_DOUBLE_EQ(loadHouseParams(saved).pv_rated_kw, drawHouseParams(9, 52).pv_rated_kw);
  std::ifstream in(out);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["operation"]["mode"], "min_consumption");
  const auto lower = j["range"]["lower_kw"].get<std::vector<double>>();
  const auto plan = j["operation"]["plan"]["net_kw"].get<std::vector<double>>();
  EXPECT_NEAR(plan[0], lower[0], 1e-9) << "unserved operation is the lower-bound plan";
  std::remove(saved.c_str());
  std::remove(out.c_str());
}

TEST(house_flex, BadInputGivesExitCode2) {
  const std::string house = "/tmp/house_flex_bad_house.json", out = "/tmp/house_flex_bad_out.json";
  {
    std::ofstream f(house);
    f << R"({"house_id": 3, "battery_charge_eff": 1.7})";
  }
  EXPECT_EQ(runCli({"flex", "--house", house, "--at", "10:00", "--out", out}), gei::kExitBadInput);
  saveHouseParams(drawHouseParams(3, 3), house);
  EXPECT_EQ(runCli({"flex", "--house", house, "--at", "25:00", "--out", out}), gei::kExitBadInput);
  EXPECT_EQ(runCli({"flex", "--house", "/nonexistent.json", "--at", "10:00", "--out", out}), gei::kExitBadInput);
  EXPECT_EQ(runCli({"flex", "--house", house, "--at", "10:00", "--out", out, "--dispatch", "max"}),
            gei::kExitBadInput);
  EXPECT_EQ(runCli({"flex", "--house", house, "--draw-id", "3", "--at", "10:00", "--out", out}), gei::kExitBadInput);
  EXPECT_EQ(runCli({"flex", "--at", "10:00", "--out", out}), gei::kExitBadInput);
  std::remove(house.c_str());
}
