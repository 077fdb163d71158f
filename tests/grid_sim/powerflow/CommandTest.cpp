#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "common/core/ExitCode.h"
#include "grid_sim/powerflow/PowerflowCommand.h"

namespace {
int runCli(std::vector<std::string> args) {
  CLI::App app{"test"};
  int code = -1;
  gei::powerflow::addPowerflowCommand(app, code);
  std::vector<const char*> argv{"grid_sim"};
  for (auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return code;
}
}  // namespace

TEST(powerflow_cli, WritesOneRowPerEnergizedNode) {
  std::string out = testing::TempDir() + "pf_v.csv";
  int code = runCli({"powerflow", "--feeder", "data/ieee123/ieee123.dss", "--taps", "data/ieee123/kersting_taps.csv",
                     "--out", out});
  EXPECT_EQ(code, gei::kExitOk);
  std::ifstream in(out);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "bus,phase,v_pu,angle_deg");
  int rows = 0;
  bool saw_rg1 = false;
  while (std::getline(in, line)) {
    ++rows;
    if (line.rfind("150r,1,1.04", 0) == 0) saw_rg1 = true;
  }
  EXPECT_EQ(rows, 278);  // all 278 nodes of the IEEE 123 data are energized
  EXPECT_TRUE(saw_rg1);  // regulator output bus at Kersting's 1.0437 pu
}

TEST(powerflow_cli, BadInputExitsWithTwo) {
  std::string out = testing::TempDir() + "pf_bad.csv";
  EXPECT_EQ(runCli({"powerflow", "--feeder", "tests/data/feeder/no_such.dss", "--out", out}), gei::kExitBadInput);
  EXPECT_EQ(runCli({"powerflow", "--feeder", "data/ieee123/ieee123.dss", "--taps", "tests/data/feeder/small_master.dss",
                    "--out", out}),
            gei::kExitBadInput);
}
