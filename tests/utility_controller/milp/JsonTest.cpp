// Snapshot and plan JSON, and the `plan` subcommand.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/core/Error.h"
#include "common/core/ExitCode.h"
#include "tests/utility_controller/milp/SmallFeeder.h"
#include "utility_controller/milp/BlackStartJson.h"
#include "utility_controller/milp/BlackStartPlanner.h"
#include "utility_controller/milp/PlanCommand.h"

namespace gei::milp {
namespace {

using test::SmallFeeder;

SmallFeeder jsonFeeder() {
  SmallFeeder f(4);
  const int g = f.block("G", true, 0), b1 = f.block("B1"), t = f.block("TG");
  const int ng = f.bus("g", g, true), n1 = f.bus("1", b1), n2 = f.bus("2", b1, false, false, {true, false, true});
  const int nt = f.bus("tg", t, false, true);
  f.line(n1, n2);
  f.sw("S1", SwitchKind::Esw, ng, n1);
  f.sw("S14", SwitchKind::Ssw, n1, nt);
  f.gfm("BESS1", ng, 30.0);
  f.pv("PV1", n2, 5.0);
  f.geiHouse("h1", n2, 0.5, 3.0, {true, false, false});
  f.passiveHouse("p1", n1, 2.0);
  f.tg(nt, 300.0, 3);
  return f;
}

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("milp_test_" + name)).string();
}

TEST(milp_json, SnapshotRoundTrip) {
  const auto in = jsonFeeder().in;
  const auto path = tempPath("snapshot.json");
  writeSnapshot(path, in);
  const auto back = readSnapshot(path);
  EXPECT_EQ(snapshotToJson(back), snapshotToJson(in));
  EXPECT_EQ(back.network.lines[2].switch_index, 1);
  EXPECT_EQ(back.network.buses[2].phases, (PhaseSet{true, false, true}));
  EXPECT_EQ(back.tg.available, in.tg.available);
}

TEST(milp_json, PlanRoundTrip) {
  const auto in = jsonFeeder().in;
  const auto r = planStep(in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal) << r.log.front();
  const auto path = tempPath("plan.json");
  writePlan(path, r.plan);
  const auto back = readPlan(path);
  EXPECT_EQ(planToJson(back), planToJson(r.plan));
  EXPECT_EQ(back.switch_closed, r.plan.switch_closed);
}

void expectError(nlohmann::json j, const std::string& needle) {
  try {
    snapshotFromJson(j, "snap.json");
    FAIL() << "expected InputError containing " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("snap.json"), std::string::npos) << e.what();
  }
}

TEST(milp_json, BadSnapshotsGetClearErrors) {
  const auto good = snapshotToJson(jsonFeeder().in);
  auto j = good;
  j["network"]["lines"][0]["from"] = "nowhere";
  expectError(j, "network.lines[0].from: no bus named \"nowhere\"");
  j = good;
  j["gfms"][0]["colour"] = "red";
  expectError(j, "gfms[0].colour: unknown key");
  j = good;
  j["houses"][0].erase("upper_kw");
  expectError(j, "houses[0].upper_kw: missing");
  j = good;
  j["horizon"]["n"] = "twelve";
  expectError(j, "horizon.n: expected an integer");
  j = good;
  j["houses"][0]["upper_kw"] = {1.0, 2.0};
  expectError(j, "houses[0].upper_kw: expected 4 values");
  j = good;
  j["network"]["switches"][0]["kind"] = "BREAKER";
  expectError(j, "network.switches[0].kind");
  EXPECT_THROW(readSnapshot(tempPath("does_not_exist.json")), InputError);
  const auto bad = tempPath("bad.json");
  std::ofstream(bad) << "{ not json";
  EXPECT_THROW(readSnapshot(bad), InputError);
}

int runPlan(const std::vector<std::string>& args) {
  CLI::App app("test");
  int code = -1;
  addPlanCommand(app, code);
  std::vector<const char*> argv = {"utility_controller"};
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return code;
}

TEST(milp_plan_command, SolvesASnapshot) {
  const auto snap = tempPath("cmd_snapshot.json"), out = tempPath("cmd_plan.json");
  std::filesystem::remove(out);
  writeSnapshot(snap, jsonFeeder().in);
  EXPECT_EQ(runPlan({"plan", "--snapshot", snap, "--out", out}), kExitOk);
  const auto plan = readPlan(out);
  EXPECT_EQ(plan.source, PlanSource::Milp);
  EXPECT_GT(plan.servedEnergyKwh(), 0.0);
  // Warm start from the plan just written.
  EXPECT_EQ(runPlan({"plan", "--snapshot", snap, "--out", out, "--previous", out}), kExitOk);
  const auto bad = tempPath("cmd_bad.json");
  std::ofstream(bad) << "{}";
  EXPECT_EQ(runPlan({"plan", "--snapshot", bad, "--out", out}), kExitBadInput);
}

}  // namespace
}  // namespace gei::milp
