#include "common/lockstep/StepBarrier.h"

#include <gtest/gtest.h>

using gei::lockstep::Clock;
using gei::lockstep::Completion;
using gei::lockstep::StepBarrier;
using namespace std::chrono_literals;

namespace {
const auto t0 = Clock::time_point{} + 100s;
}

TEST(lockstep_StepBarrier, CompletesWhenAllArrive) {
  StepBarrier b;
  b.begin(3, 2, {"house_1", "house_2", "utility"}, Completion::kStepDone, t0 + 10s);
  EXPECT_EQ(b.poll(t0), StepBarrier::State::kWaiting);
  EXPECT_TRUE(b.stepDone("house_1", 3, 2, true));
  EXPECT_TRUE(b.stepDone("utility", 3, 2, true));
  EXPECT_EQ(b.poll(t0 + 1s), StepBarrier::State::kWaiting);
  ASSERT_EQ(b.missing().size(), 1u);
  EXPECT_EQ(b.missing()[0].participant, "house_2");
  EXPECT_TRUE(b.stepDone("house_2", 3, 2, true));
  EXPECT_EQ(b.poll(t0 + 2s), StepBarrier::State::kComplete);
  EXPECT_TRUE(b.missing().empty());
}

TEST(lockstep_StepBarrier, LateArrivalBeforeDeadlineStillCompletes) {
  StepBarrier b;
  b.begin(0, 4, {"a", "b"}, Completion::kStepDone, t0 + 5s);
  b.stepDone("a", 0, 4, true);
  EXPECT_EQ(b.poll(t0 + 4900ms), StepBarrier::State::kWaiting);
  b.stepDone("b", 0, 4, true);
  EXPECT_EQ(b.poll(t0 + 4950ms), StepBarrier::State::kComplete);
}

TEST(lockstep_StepBarrier, NeverArrivingParticipantIsNamedAtTheDeadline) {
  StepBarrier b;
  b.begin(1, 2, {"house_38", "house_99"}, Completion::kStepDone, t0 + 5s);
  b.stepDone("house_99", 1, 2, true);
  EXPECT_EQ(b.poll(t0 + 4s), StepBarrier::State::kWaiting);
  EXPECT_EQ(b.poll(t0 + 5s), StepBarrier::State::kTimedOut);
  ASSERT_EQ(b.missing().size(), 1u);
  EXPECT_EQ(b.missing()[0].participant, "house_38");
  EXPECT_EQ(b.missing()[0].reason, "no StepDone");
}

TEST(lockstep_StepBarrier, StaleOrForeignMessagesDoNotCount) {
  StepBarrier b;
  b.begin(2, 4, {"a"}, Completion::kStepDone, t0 + 5s);
  EXPECT_FALSE(b.stepDone("a", 1, 4, true));        // previous step
  EXPECT_FALSE(b.stepDone("a", 2, 2, true));        // other phase
  EXPECT_FALSE(b.stepDone("intruder", 2, 4, true));  // not expected
  EXPECT_EQ(b.poll(t0), StepBarrier::State::kWaiting);
}

TEST(lockstep_StepBarrier, NeedsTheSampleAsWellAsTheStepDone) {
  // DDS orders nothing across topics: a StepDone may overtake the sample it announces.
  StepBarrier b;
  b.begin(5, 4, {"house_1"}, Completion::kStepDoneAndSample, t0 + 5s);
  b.stepDone("house_1", 5, 4, true);
  EXPECT_EQ(b.poll(t0), StepBarrier::State::kWaiting);
  ASSERT_EQ(b.missing().size(), 1u);
  EXPECT_EQ(b.missing()[0].reason, "StepDone but no sample");
  EXPECT_FALSE(b.sample("house_1", 4, 4));  // a sample of another step
  EXPECT_FALSE(b.sample("house_1", 5, 2));  // ... or of another phase's topic
  EXPECT_TRUE(b.sample("house_1", 5, 4));
  EXPECT_EQ(b.poll(t0), StepBarrier::State::kComplete);
}

TEST(lockstep_StepBarrier, TheSampleStandsForTheStepDone) {
  StepBarrier b;
  b.begin(7, 2, {"house_1", "house_2"}, Completion::kSample, t0 + 5s);
  EXPECT_TRUE(b.sample("house_1", 7, 2));
  // A StepDone alone (a house that could not write its range says so) is not its range.
  EXPECT_TRUE(b.stepDone("house_2", 7, 2, false));
  EXPECT_EQ(b.poll(t0), StepBarrier::State::kWaiting);
  ASSERT_EQ(b.missing().size(), 1u);
  EXPECT_EQ(b.missing()[0].participant, "house_2");
  EXPECT_EQ(b.missing()[0].reason, "StepDone but no sample");
  EXPECT_FALSE(b.sample("house_2", 7, 4));  // its meter reading is another phase's
  EXPECT_EQ(b.poll(t0 + 5s), StepBarrier::State::kTimedOut);
  EXPECT_EQ(b.failed(), std::vector<std::string>{"house_2"});
  b.begin(7, 4, {"house_1"}, Completion::kSample, t0 + 5s);
  EXPECT_EQ(b.missing()[0].reason, "no sample");
  EXPECT_TRUE(b.sample("house_1", 7, 4));
  EXPECT_EQ(b.poll(t0), StepBarrier::State::kComplete);
}

TEST(lockstep_StepBarrier, ReportsFailedParticipants) {
  StepBarrier b;
  b.begin(0, 2, {"a", "b"}, Completion::kStepDone, t0 + 5s);
  b.stepDone("a", 0, 2, false);
  b.stepDone("b", 0, 2, true);
  EXPECT_EQ(b.poll(t0), StepBarrier::State::kComplete);
  EXPECT_EQ(b.failed(), std::vector<std::string>{"a"});
}
