// One utility at a time: a second concurrent utility's plans are refused and counted; once
// the first leaves, the next one is taken (a restarted utility). Over real DDS.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "common/dds/WriterGate.h"
#include "idl/GeiTopicsPubSubTypes.h"

using namespace std::chrono;
using Plan = gei::msg::ControlPlanPubSubType;

namespace {
constexpr int kDomain = 136;
const std::string kQos = "data/dds/gei_qos.xml";

template <class Pred>
bool eventually(Pred pred, steady_clock::duration timeout = seconds(15)) {
  const auto end = steady_clock::now() + timeout;
  while (steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(milliseconds(20));
  }
  return pred();
}

gei::msg::ControlPlan plan(int step, const std::string& policy) {
  gei::msg::ControlPlan p;
  p.step(step);
  p.policy(policy);
  return p;
}
}  // namespace

TEST(dds_WriterGate, OneUtilityAtATimeAndARestartedOneIsTaken) {
  gei::dds::Participant sim({kDomain, "grid_sim", kQos});
  gei::dds::Reader<Plan> plans(sim, "ControlPlan");
  auto gate = std::make_shared<gei::dds::SingleParticipantGate>();
  plans.setGate(gate);
  std::mutex m;
  std::vector<std::string> got;
  plans.onSamples([&](std::vector<gei::msg::ControlPlan> v) {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& p : v) got.push_back(p.policy());
  });
  auto count = [&](const std::string& who) {
    std::lock_guard<std::mutex> lock(m);
    return std::count(got.begin(), got.end(), who);
  };

  auto first = std::make_unique<gei::dds::Participant>(gei::dds::ParticipantOptions{kDomain, "utility", kQos});
  auto first_out = std::make_unique<gei::dds::Writer<Plan>>(*first, "ControlPlan");
  ASSERT_TRUE(eventually([&] { return first_out->matched() > 0; }));
  ASSERT_TRUE(first_out->write(plan(0, "first")));
  ASSERT_TRUE(eventually([&] { return count("first") == 1; }));

  // A second utility beside it: matched, but its plans are refused and counted.
  gei::dds::Participant second({kDomain, "utility", kQos});
  gei::dds::Writer<Plan> second_out(second, "ControlPlan");
  ASSERT_TRUE(eventually([&] { return second_out.matched() > 0; }));
  ASSERT_TRUE(second_out.write(plan(1, "second")));
  ASSERT_TRUE(first_out->write(plan(1, "first")));
  ASSERT_TRUE(eventually([&] { return count("first") == 2; }));
  EXPECT_TRUE(eventually([&] { return gate->refused() >= 1; }));
  EXPECT_EQ(count("second"), 0);
  EXPECT_FALSE(gate->lastRefused().empty());

  // The first leaves: the second is the utility now.
  first_out.reset();
  first.reset();
  EXPECT_TRUE(eventually([&] {
    second_out.write(plan(2, "second"));
    return count("second") >= 1;
  }));
}

// Without DDS: a restarted utility refused while the dead one's lease runs out is not a
// second utility once it is taken; one never taken is.
TEST(dds_WriterGate, RefusalsOfALaterAdmittedParticipantAreNotCounted) {
  gei::dds::SingleParticipantGate gate;
  gei::dds::WriterGate::Prefix first, restarted, intruder;
  first.value[0] = 1;
  restarted.value[0] = 2;
  intruder.value[0] = 3;
  EXPECT_TRUE(gate.admit(first));
  EXPECT_FALSE(gate.admit(restarted));
  EXPECT_FALSE(gate.admit(restarted));
  EXPECT_FALSE(gate.admit(intruder));
  EXPECT_EQ(gate.refused(), 3);
  gate.unmatched(first);
  EXPECT_TRUE(gate.admit(restarted));
  EXPECT_FALSE(gate.admit(intruder));
  EXPECT_EQ(gate.refused(), 2) << "only the intruder's two";
}
