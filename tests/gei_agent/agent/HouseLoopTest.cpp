// One house's lockstep without DDS: what it says for the samples it hears, in the orders
// DDS may deliver them (after a restart, history brings several topics' last samples at once).
#include "gei_agent/agent/HouseLoop.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "common/scenario/ScenarioLoader.h"

namespace gei::agent {
namespace {

constexpr int kHouse = 59;
constexpr std::uint64_t kRunId = 4242;

// A house whose only state is the energy it drew so far: its reading is its dispatch.
class CountingHouse : public HouseBehaviour {
 public:
  bool hasGei() const override { return true; }
  state::FlexRange estimateRange(SimSeconds, int, int horizon) override {
    state::FlexRange r;
    r.lower_kw.assign(horizon, 0.0);
    r.upper_kw.assign(horizon, 5.0);
    return r;
  }
  MeterOutcome operate(SimSeconds, int, bool served, const std::vector<double>* dispatch_kw) override {
    const double p = served && dispatch_kw != nullptr ? dispatch_kw->front() : 0.0;
    drawn_kw += p;
    ++steps;
    return {p, 0.0, ""};
  }
  std::string logHeader() const override { return "steps,drawn_kw"; }
  std::string lastLogLine() const override { return std::to_string(steps) + "," + std::to_string(drawn_kw); }
  void saveCheckpoint(io::CheckpointWriter& w) const override {
    w.put("test.steps", steps);
    w.put("test.drawn_kw", drawn_kw);
  }
  void restoreCheckpoint(const io::CheckpointReader& r) override {
    steps = static_cast<int>(r.integer("test.steps"));
    drawn_kw = r.number("test.drawn_kw");
  }
  int steps = 0;
  double drawn_kw = 0;
};

class RecordingOutbox : public HouseOutbox {
 public:
  bool range(const gei::msg::FlexibilityRange& r) override {
    ranges.push_back(r.step());
    return true;
  }
  bool reading(const gei::msg::MeterReading& m) override {
    readings.push_back(m);
    return true;
  }
  bool done(int step, int phase, bool, const std::string& note) override {
    dones.push_back(std::to_string(step) + "/" + std::to_string(phase) + " " + note);
    return true;
  }
  std::vector<int> ranges;
  std::vector<gei::msg::MeterReading> readings;
  std::vector<std::string> dones;
};

class agent_HouseLoop : public ::testing::Test {
 protected:
  agent_HouseLoop()
      : s_(scenario::loadScenario("tests/data/scenarios/five_houses.yaml")),
        log_("house_loop_test", std::make_shared<spdlog::sinks::null_sink_mt>()),
        dir_(std::filesystem::temp_directory_path() / ("house_loop_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                                       "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    std::filesystem::remove_all(dir_);
  }
  ~agent_HouseLoop() override { std::filesystem::remove_all(dir_); }

  gei::msg::SimClock rangesClock(int k) const {
    gei::msg::SimClock c;
    c.step(k);
    c.phase(2);
    c.sim_time_s(s_.stepTime(k));
    c.dt_s(s_.dt_s);
    c.horizon(s_.horizon);
    c.total_steps(s_.steps());
    c.run_id(kRunId);
    return c;
  }
  static gei::msg::MeterStatus status(int k) {
    gei::msg::MeterStatus m;
    m.house_id(kHouse);
    m.step(k);
    m.energized(true);
    m.voltage_pu(1.0);
    return m;
  }
  gei::msg::DispatchSignal dispatch(int k, double kw) const {
    gei::msg::DispatchSignal d;
    d.house_id(kHouse);
    d.step(k);
    d.served(true);
    d.p_ref_kw(std::vector<double>(s_.horizon, kw));
    return d;
  }
  // Step k heard in grid_sim's order: the ranges clock, then the dispatch and the status.
  void liveStep(HouseLoop& loop, int k, double kw) {
    loop.onClocks({rangesClock(k)});
    loop.onDispatch({dispatch(k, kw)});
    loop.onStatus({status(k)});
  }

  scenario::Scenario s_;
  spdlog::logger log_;
  std::filesystem::path dir_;
};

TEST_F(agent_HouseLoop, AStatusHeardBeforeItsClockWaitsForTheClock) {
  CountingHouse house;
  RecordingOutbox out;
  HouseLoop loop(s_, kHouse, house, log_, out, "", {});
  loop.onStatus({status(0)});
  loop.onDispatch({dispatch(0, 2.0)});
  EXPECT_TRUE(out.readings.empty()) << "no reading before the step's range";
  loop.onClocks({rangesClock(0)});
  ASSERT_EQ(out.ranges, std::vector<int>{0});
  ASSERT_EQ(out.readings.size(), 1u) << "the step is operated once its clock is in";
  EXPECT_EQ(out.readings[0].step(), 0);
  EXPECT_DOUBLE_EQ(out.readings[0].p_kw(), 2.0);
}

TEST_F(agent_HouseLoop, AResumedHouseOperatesTheStepWhoseStatusCameBeforeItsClock) {
  {
    CountingHouse house;
    RecordingOutbox out;
    HouseLoop loop(s_, kHouse, house, log_, out, dir_.string(), {});
    liveStep(loop, 0, 1.0);
    liveStep(loop, 1, 2.0);
    loop.onClocks({rangesClock(2)});  // its range for step 2 is out; then it dies
    ASSERT_EQ(out.readings.size(), 2u);
  }
  CountingHouse house;
  RecordingOutbox out;
  AgentFaults resume;
  resume.resume = true;
  HouseLoop loop(s_, kHouse, house, log_, out, dir_.string(), resume);
  EXPECT_EQ(loop.startNote(), "checkpoint after step 1");
  // DDS history hands the restarted process the status and dispatch of step 2 before its clock.
  loop.onStatus({status(2)});
  loop.onDispatch({dispatch(2, 3.0)});
  loop.onClocks({rangesClock(2)});
  ASSERT_EQ(out.readings.size(), 1u) << "step 2 operated by the resumed house";
  EXPECT_EQ(out.readings[0].step(), 2);
  EXPECT_EQ(house.steps, 3) << "restored after step 1, then step 2";
  EXPECT_DOUBLE_EQ(house.drawn_kw, 6.0);
}

TEST_F(agent_HouseLoop, AnOldStatusIsDroppedOnceALaterClockIsIn) {
  CountingHouse house;
  RecordingOutbox out;
  HouseLoop loop(s_, kHouse, house, log_, out, "", {});
  liveStep(loop, 0, 1.0);
  // Step 1's status arrives, but its clock never did (the house was away); step 2's comes.
  loop.onStatus({status(1)});
  loop.onClocks({rangesClock(2)});
  loop.onDispatch({dispatch(2, 4.0)});
  loop.onStatus({status(2)});
  ASSERT_EQ(out.readings.size(), 2u);
  EXPECT_EQ(out.readings[1].step(), 2) << "step 1 skipped, step 2 operated";
}

// grid_sim lists the house absent at every clock although it says "back" each time (it does
// not hear the house): after three such steps the loop asks to join the bus again; a house
// taken back in between never does.
TEST_F(agent_HouseLoop, CountedAbsentAfterSayingBackThreeTimesAsksToJoinAgain) {
  CountingHouse house;
  RecordingOutbox out;
  HouseLoop loop(s_, kHouse, house, log_, out, "", {});
  liveStep(loop, 0, 1.0);
  auto absentClock = [&](int k) {
    auto c = rangesClock(k);
    c.absent_houses({kHouse});
    return c;
  };
  loop.onClocks({absentClock(1)});
  loop.onClocks({absentClock(2)});
  EXPECT_FALSE(loop.wantsRejoin());
  loop.onClocks({absentClock(3)});
  EXPECT_TRUE(loop.wantsRejoin());
  EXPECT_EQ(out.dones, (std::vector<std::string>{"1/0 back", "2/0 back", "3/0 back"}));
  loop.rejoined();
  EXPECT_FALSE(loop.wantsRejoin());

  HouseLoop taken_back(s_, kHouse, house, log_, out, "", {});
  liveStep(taken_back, 0, 1.0);
  taken_back.onClocks({absentClock(1)});
  taken_back.onClocks({absentClock(2)});
  liveStep(taken_back, 3, 1.0);
  taken_back.onClocks({absentClock(4)});
  EXPECT_FALSE(taken_back.wantsRejoin()) << "a house heard again in between counts anew";
}

// Counted absent after a silence longer than the participant's lease (a cut link): the
// others have dropped its participant, so the house asks for a new one at once, and says
// "back" again on it. A shorter silence asks for nothing.
TEST_F(agent_HouseLoop, CountedAbsentAfterASilenceLongerThanTheLeaseAsksToJoinAgainAtOnce) {
  CountingHouse house;
  RecordingOutbox out;
  auto absentClock = [&](int k) {
    auto c = rangesClock(k);
    c.absent_houses({kHouse});
    return c;
  };
  HouseLoop cut(s_, kHouse, house, log_, out, "", {});
  cut.rejoinAfterSilence(std::chrono::milliseconds(50));
  liveStep(cut, 0, 1.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  cut.onDispatch({dispatch(1, 0.0)});  // the first sample back need not be the one saying absent
  EXPECT_FALSE(cut.wantsRejoin());
  cut.onClocks({absentClock(1)});
  EXPECT_TRUE(cut.wantsRejoin());
  cut.rejoined();
  EXPECT_FALSE(cut.wantsRejoin());
  cut.onClocks({absentClock(1)});  // the new participant's first clock (transient-local)
  EXPECT_FALSE(cut.wantsRejoin()) << "heard at once on the new participant";
  EXPECT_EQ(out.dones, (std::vector<std::string>{"1/0 back", "1/0 back"}));

  RecordingOutbox out2;
  HouseLoop late(s_, kHouse, house, log_, out2, "", {});
  late.rejoinAfterSilence(std::chrono::seconds(10));
  liveStep(late, 0, 1.0);
  late.onClocks({absentClock(1)});
  EXPECT_FALSE(late.wantsRejoin()) << "counted absent without a long silence: one missed deadline";
}

// Served at step 1 without its dispatch (the utility died before sending it): the house
// follows step 0's dispatch for step 1 on, says so, and keeps step 0's as the one it holds.
TEST_F(agent_HouseLoop, AServedStepWithoutItsDispatchFollowsTheLastOne) {
  s_.runtime.phase_deadline_s = 0.2;  // 0.1 s of waiting for a dispatch
  CountingHouse house;
  RecordingOutbox out;
  HouseLoop loop(s_, kHouse, house, log_, out, "", {});
  auto d0 = dispatch(0, 0.0);
  std::vector<double> plan(static_cast<std::size_t>(s_.horizon));
  for (std::size_t j = 0; j < plan.size(); ++j) plan[j] = 1.0 + static_cast<double>(j);
  d0.p_ref_kw(plan);
  loop.onClocks({rangesClock(0)});
  loop.onDispatch({d0});
  loop.onStatus({status(0)});
  loop.onClocks({rangesClock(1)});
  loop.onStatus({status(1)});
  EXPECT_EQ(out.readings.size(), 1u) << "step 1 waits for its dispatch";
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  loop.onTimer(std::chrono::seconds(1), false);
  ASSERT_EQ(out.readings.size(), 2u);
  EXPECT_DOUBLE_EQ(out.readings[1].p_kw(), 2.0) << "step 0's plan for step 1";
  ASSERT_FALSE(out.dones.empty());
  EXPECT_NE(out.dones.back().find("following step 0's"), std::string::npos) << out.dones.back();
  // Step 2 without a dispatch again: still step 0's plan, two intervals on.
  loop.onClocks({rangesClock(2)});
  loop.onStatus({status(2)});
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  loop.onTimer(std::chrono::seconds(2), false);
  ASSERT_EQ(out.readings.size(), 3u);
  EXPECT_DOUBLE_EQ(out.readings[2].p_kw(), 3.0);
}

}  // namespace
}  // namespace gei::agent
