// Keyed, per-house topics over real DDS (loopback, an isolated domain id).
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

#include "common/dds/Endpoints.h"
#include "idl/GeiTopicsPubSubTypes.h"

using namespace std::chrono;
using gei::msg::MeterStatus;
using gei::msg::MeterStatusPubSubType;

namespace {
constexpr int kDomain = 171;
const std::string kQos = "data/dds/gei_qos.xml";

template <class Pred>
bool waitUntil(gei::dds::Participant& p, Pred pred, seconds timeout = seconds(10)) {
  const auto end = steady_clock::now() + timeout;
  while (steady_clock::now() < end) {
    if (pred()) return true;
    p.waitForData(milliseconds(50));
  }
  return pred();
}
}  // namespace

TEST(dds_Keyed, HouseReaderSeesOnlyItsOwnHouseAcrossManyHouses) {
  gei::dds::Participant sim({kDomain, "grid_sim", kQos});
  gei::dds::Participant house({kDomain, "house_42", kQos});
  std::vector<int> ids;
  for (int id = 1; id <= 85; ++id) ids.push_back(id);
  gei::dds::HouseWriter<MeterStatusPubSubType> writer(sim, "MeterStatus", ids);
  gei::dds::HouseReader<MeterStatusPubSubType> mine(house, "MeterStatus", 42);
  ASSERT_TRUE(waitUntil(house, [&] { return writer.matched() > 0 && mine.matched() > 0; }));
  // Matched with house 42's writer only: no other house's sample can reach this process.
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(mine.matched(), 1);
  EXPECT_EQ(writer.matched(), 1);

  // 85 houses x 2 steps, each on its house's topic.
  int written = 0;
  for (int step = 0; step < 2; ++step)
    for (int id = 1; id <= 85; ++id) {
      MeterStatus m;
      m.house_id(id);
      m.step(step);
      m.energized(id % 2 == 0);
      m.voltage_pu(1.0);
      ASSERT_TRUE(writer.write(m)) << "house " << id << " refused";
      ++written;
    }
  EXPECT_EQ(written, 170);
  std::vector<MeterStatus> got;
  ASSERT_TRUE(waitUntil(house, [&] {
    for (auto& m : mine.takeAll()) got.push_back(m);
    return got.size() >= 2;
  }));
  std::this_thread::sleep_for(milliseconds(300));  // anything else would arrive by now
  for (auto& m : mine.takeAll()) got.push_back(m);
  ASSERT_EQ(got.size(), 2u);
  for (const auto& m : got) EXPECT_EQ(m.house_id(), 42);
  EXPECT_EQ(got[0].step(), 0);
  EXPECT_EQ(got[1].step(), 1);
  // A house the writer has no topic for is refused, not sent anywhere.
  MeterStatus stranger;
  stranger.house_id(86);
  EXPECT_FALSE(writer.write(stranger));
}

TEST(dds_Keyed, ASampleUnderAnotherHousesKeyIsDroppedAndCounted) {
  gei::dds::Participant sim({kDomain + 8, "grid_sim", kQos});
  gei::dds::Participant house({kDomain + 8, "house_42", kQos});
  // A writer on house 42's topic that puts house 43's id in a sample.
  gei::dds::Writer<MeterStatusPubSubType> w(sim, gei::dds::houseTopic("MeterStatus", 42),
                                            gei::dds::EndpointOptions::profileOf("MeterStatus"));
  gei::dds::HouseReader<MeterStatusPubSubType> mine(house, "MeterStatus", 42);
  ASSERT_TRUE(waitUntil(house, [&] { return w.matched() > 0 && mine.matched() > 0; }));
  MeterStatus m;
  m.house_id(43);
  m.step(0);
  ASSERT_TRUE(w.write(m));
  m.house_id(42);
  m.step(1);
  ASSERT_TRUE(w.write(m));
  std::vector<MeterStatus> got;
  ASSERT_TRUE(waitUntil(house, [&] {
    for (auto& x : mine.takeAll()) got.push_back(x);
    return !got.empty();
  }));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].step(), 1);
  EXPECT_EQ(mine.foreignSamples(), 1);
}

TEST(dds_Keyed, PlainReaderOfAKeyedTopicKeepsEveryHouse) {
  // The utility reads every house's FlexibilityRange: one instance per house must fit.
  gei::dds::Participant a({kDomain + 1, "houses", kQos});
  gei::dds::Participant u({kDomain + 1, "utility", kQos});
  gei::dds::Writer<gei::msg::FlexibilityRangePubSubType> w(a, "FlexibilityRange");
  gei::dds::Reader<gei::msg::FlexibilityRangePubSubType> r(u, "FlexibilityRange");
  ASSERT_TRUE(waitUntil(u, [&] { return w.matched() > 0 && r.matched() > 0; }));
  for (int id = 1; id <= 85; ++id) {
    gei::msg::FlexibilityRange m;
    m.house_id(id);
    m.step(0);
    m.lower_kw(std::vector<double>(12, 1.0));
    m.upper_kw(std::vector<double>(12, 2.0));
    ASSERT_TRUE(w.write(m));
  }
  std::set<int> ids;
  ASSERT_TRUE(waitUntil(u, [&] {
    for (auto& m : r.takeAll()) ids.insert(m.house_id());
    return ids.size() == 85;
  }));
}
