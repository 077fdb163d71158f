// The dashboard's logic without DDS or HTTP: the replay reader on a hand-written run
// folder, the shared model, the feeder's drawing of the five-house scenario.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <unistd.h>

#include "common/core/Error.h"
#include "common/feeder/DssParser.h"
#include "common/scenario/ScenarioLoader.h"
#include "dashboard/core/DashboardModel.h"
#include "dashboard/core/FeederLayout.h"
#include "dashboard/core/RunReplay.h"

namespace fs = std::filesystem;
using namespace gei::dashboard;

namespace {
const char* kFive = "tests/data/scenarios/five_houses.yaml";

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// Two steps of a five-house run, as grid_sim's recorder writes them (headers verbatim).
fs::path smallRun() {
  const fs::path dir = fs::temp_directory_path() / ("gei_dash_core_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  write(dir / "GridState.csv", "step,time,tg_available,tg_connected,served_houses\n0,09:00,0,0,0\n1,09:15,0,0,2\n");
  write(dir / "blocks.csv",
        "step,time,block,energized,island\n0,09:00,G1,1,0\n0,09:00,B4,0,-1\n1,09:15,G1,1,0\n1,09:15,B4,1,0\n");
  write(dir / "switches.csv", "step,time,switch,closed\n0,09:00,S5,0\n1,09:15,S5,1\n");
  write(dir / "gfm.csv",
        "step,time,gfm,p_kw,q_kvar,f_hz,soc,energy_kwh,rocof_hz_s,nadir_hz\n0,09:00,BESS1,0,0,60,0.9,90,0,60\n"
        "1,09:15,BESS1,1.5,0.1,59.99,0.89,89,-0.02,59.98\n");
  write(dir / "GridEvents.csv",
        "step,time,houses_served,gei_houses_served,restored_kwh,refused_commands,absent_houses,events\n"
        "0,09:00,2,1,0.1,0,,switch S5 closed\n"
        "1,09:15,2,1,0.2,1,90,\"refused S7: angle 25 deg, slip 0.1 Hz; house 90 absent\"\n");
  write(dir / "ControlPlan.csv", "step,time,policy,fallback,kind,name,value,value2\n0,09:00,mpc,0,solve,,12.5,0.004\n"
                                 "0,09:00,mpc,0,switch,S5,1,0\n");
  write(dir / "houses.csv", "step,time,house,gei,served,lower_kw,upper_kw,dispatch_kw,meter_kw\n"
                            "0,09:00,38,1,1,0,1,1,1\n0,09:00,50,0,1,0,1,1,1\n0,09:00,59,1,0,nan,nan,nan,0\n");
  return dir;
}
}  // namespace

// smallRun() for one test, removed after it.
struct ScratchRun {
  fs::path dir = smallRun();
  ~ScratchRun() { fs::remove_all(dir); }
};

TEST(DashboardReplay, SplitsQuotedCsvFields) {
  EXPECT_EQ(splitCsvLine("a,\"b, c\",\"say \"\"hi\"\"\","), (std::vector<std::string>{"a", "b, c", "say \"hi\"", ""}));
}

TEST(DashboardReplay, ReadsAHandWrittenRun) {
  const auto s = gei::scenario::loadScenario(kFive);
  const ScratchRun scratch;
  const auto run = loadRun(scratch.dir, s);
  ASSERT_EQ(run.steps.size(), 2u);
  EXPECT_FALSE(run.finished);  // no final clock, no summary.json
  const auto& k1 = run.steps[1];
  ASSERT_TRUE(k1.grid);
  EXPECT_EQ(k1.grid->blocks.size(), 2u);
  EXPECT_TRUE(k1.grid->blocks[1].energized);
  EXPECT_TRUE(k1.grid->switches[0].closed);
  EXPECT_DOUBLE_EQ(k1.grid->gfms[0].f_hz, 59.99);
  // Served at the start of step 1: those served during step 0.
  EXPECT_EQ(k1.grid->served_houses, (std::vector<int>{38, 50}));
  EXPECT_TRUE(run.steps[0].grid->served_houses.empty());
  ASSERT_TRUE(k1.events);
  EXPECT_EQ(k1.events->events, (std::vector<std::string>{"refused S7: angle 25 deg, slip 0.1 Hz", "house 90 absent"}));
  EXPECT_EQ(k1.events->absent_houses, (std::vector<int>{90}));
  ASSERT_TRUE(run.steps[0].plan);
  EXPECT_DOUBLE_EQ(run.steps[0].plan->gap, 0.004);
  EXPECT_FALSE(run.steps[0].plan->solve_s);  // not in the CSVs
  EXPECT_FALSE(k1.plan);
}

TEST(DashboardReplay, NamesWhatIsMissingOrWrong) {
  const auto s = gei::scenario::loadScenario(kFive);
  const ScratchRun scratch;
  const auto& dir = scratch.dir;
  fs::remove(dir / "gfm.csv");
  EXPECT_EQ(missingRunFiles(dir), std::vector<std::string>{"gfm.csv"});
  try {
    loadRun(dir, s);
    FAIL() << "a run without gfm.csv was read";
  } catch (const gei::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lacks gfm.csv"), std::string::npos) << e.what();
  }
  const ScratchRun scratch_bad;
  const auto& bad = scratch_bad.dir;
  write(bad / "switches.csv", "step,time,switch,closed\n0,09:00,S5,maybe\n");
  try {
    loadRun(bad, s);
    FAIL() << "a damaged switches.csv was read";
  } catch (const gei::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("switches.csv:2: closed 'maybe': expected an integer"), std::string::npos)
        << e.what();
  }
}

TEST(DashboardModel, VersionsEachChangeAndShowsTheLatestGrid) {
  DashboardModel m(nlohmann::json::object(), Mode::kLive);
  EXPECT_EQ(m.state()["current_step"], -1);
  const auto v0 = m.version();
  m.setClock(0, 32400, 2);
  GridView g;
  g.blocks.push_back({"B4", true, 0});
  m.setGrid(0, 32400, g);
  m.setPlan(1, PlanView{"mpc", false, 1.25, 0.001, 3.0, 0});  // a plan before its step's grid
  EXPECT_EQ(m.version(), v0 + 3);
  auto st = m.state();
  EXPECT_EQ(st["current_step"], 0);  // step 1 has a plan but no grid yet
  EXPECT_EQ(st["steps"].size(), 2u);
  EXPECT_EQ(st["steps"][1]["plan"]["solve_s"], 1.25);
  m.setClock(0, 32400, 4);
  m.setClock(0, 32400, 3);  // an older phase arriving late changes nothing
  EXPECT_EQ(m.state()["phase"], 4);
  m.setClock(4, 36000, 0);
  EXPECT_EQ(m.state()["finished"], true);
}

TEST(DashboardModel, WaitersWakeOnChangeOrClose) {
  DashboardModel m(nlohmann::json::object(), Mode::kLive);
  const auto seen = m.version();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(m.waitNewer(seen, std::chrono::milliseconds(50)), seen);  // nothing new: the timeout
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(45));
  std::thread feed([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    m.setEvents(0, 32400, EventsView{});
  });
  EXPECT_GT(m.waitNewer(seen, std::chrono::seconds(10)), seen);
  feed.join();
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    m.close();
  });
  const auto t1 = std::chrono::steady_clock::now();
  m.waitNewer(m.version(), std::chrono::seconds(10));
  EXPECT_LT(std::chrono::steady_clock::now() - t1, std::chrono::seconds(5));
  EXPECT_TRUE(m.closed());
  closer.join();
}

TEST(DashboardLayout, DrawsTheFiveHouseFeeder) {
  const auto s = gei::scenario::loadScenario(kFive);
  const auto j = feederLayout(s, gei::feeder::loadDss(s.feeder_file));
  ASSERT_EQ(j["switches"].size(), 14u);
  int ssw = 0;
  for (const auto& w : j["switches"]) ssw += w["type"] == "SSW" ? 1 : 0;
  EXPECT_EQ(ssw, 2);  // S7 and S14
  EXPECT_EQ(j["gfms"].size(), 2u);
  EXPECT_EQ(j["houses"].size(), 5u);
  EXPECT_EQ(j["tg"]["block"], "TG");
  EXPECT_EQ(j["total_steps"], 4);
  // Every load block has lines to draw.
  for (const char* b : {"B1", "B2", "B3", "B4", "B5", "B6", "B7", "B8", "B9", "B10", "B11"}) {
    int n = 0;
    for (const auto& l : j["lines"]) n += l["block"] == b ? 1 : 0;
    EXPECT_GT(n, 0) << b;
  }
}
