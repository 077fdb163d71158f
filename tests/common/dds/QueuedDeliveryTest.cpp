// Samples handed over on Fast DDS's receive thread (Reader::onSamples, QueuedReader) and the
// Doorbell a consumer sleeps on, over real DDS (loopback, an isolated domain id).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "common/dds/Endpoints.h"
#include "common/dds/SampleQueue.h"
#include "idl/GeiTopicsPubSubTypes.h"

using namespace std::chrono;
using gei::msg::MeterStatus;
using gei::msg::MeterStatusPubSubType;

namespace {
constexpr int kDomain = 175;
const std::string kQos = "data/dds/gei_qos.xml";

MeterStatus status(int house, int step) {
  MeterStatus m;
  m.house_id(house);
  m.step(step);
  m.voltage_pu(1.0);
  return m;
}

template <class Pred>
bool eventually(Pred pred, seconds timeout = seconds(10)) {
  const auto end = steady_clock::now() + timeout;
  while (steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return pred();
}
}  // namespace

TEST(dds_Doorbell, WakesOnceEnoughSamplesRangAndTimesOutOtherwise) {
  gei::dds::Doorbell bell;
  // Nothing rings: the wait ends at its deadline.
  const auto t0 = steady_clock::now();
  bell.waitFor(1, t0 + milliseconds(50));
  EXPECT_GE(steady_clock::now() - t0, milliseconds(50));
  // Two of three wanted rang before the wait began, the third rings during it.
  bell.reset();
  bell.ring(2);
  std::thread ringer([&] {
    std::this_thread::sleep_for(milliseconds(50));
    bell.ring(1);
  });
  const auto t1 = steady_clock::now();
  bell.waitFor(3, t1 + seconds(30));
  EXPECT_LT(steady_clock::now() - t1, seconds(30));  // woken by the ring, not the deadline
  ringer.join();
  // reset() forgets them: waiting for one more times out again.
  bell.reset();
  const auto t2 = steady_clock::now();
  bell.waitFor(1, t2 + milliseconds(50));
  EXPECT_GE(steady_clock::now() - t2, milliseconds(50));
}

TEST(dds_QueuedDelivery, CallbackGetsSamplesWaitingBeforeItAndAfterInOrder) {
  gei::dds::Participant sim({kDomain, "grid_sim", kQos});
  gei::dds::Participant house({kDomain, "house_7", kQos});
  gei::dds::HouseWriter<MeterStatusPubSubType> writer(sim, "MeterStatus", {7, 8});
  gei::dds::HouseReader<MeterStatusPubSubType> mine(house, "MeterStatus", 7);
  ASSERT_TRUE(eventually([&] { return writer.matched() > 0 && mine.matched() > 0; }));
  ASSERT_TRUE(writer.write(status(7, 0)));
  ASSERT_TRUE(writer.write(status(8, 0)));  // another house's topic: never reaches house 7
  std::this_thread::sleep_for(milliseconds(300));

  std::mutex m;
  std::vector<int> steps;
  std::atomic<int> calls_on_this_thread{0};
  const auto this_thread = std::this_thread::get_id();
  mine.onSamples([&](std::vector<MeterStatus> got) {
    if (std::this_thread::get_id() == this_thread) ++calls_on_this_thread;
    std::lock_guard<std::mutex> lock(m);
    for (const auto& s : got) {
      EXPECT_EQ(s.house_id(), 7);
      steps.push_back(s.step());
    }
  });
  EXPECT_EQ(calls_on_this_thread.load(), 1);  // the sample already waiting, handed over at once
  for (int step = 1; step <= 3; ++step) {
    ASSERT_TRUE(writer.write(status(7, step)));
    ASSERT_TRUE(writer.write(status(8, step)));
  }
  ASSERT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(m);
    return steps.size() >= 4;
  }));
  std::this_thread::sleep_for(milliseconds(200));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(steps, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(mine.takeAll().empty());  // handed over, not left in the reader
}

TEST(dds_QueuedDelivery, QueuedReaderRingsPerSampleAndKeepsThemForTheConsumer) {
  gei::dds::Participant houses({kDomain + 1, "houses", kQos});
  gei::dds::Participant sim({kDomain + 1, "grid_sim", kQos});
  gei::dds::Writer<gei::msg::MeterReadingPubSubType> w(houses, "MeterReading");
  gei::dds::Doorbell bell;
  gei::dds::QueuedReader<gei::dds::Reader<gei::msg::MeterReadingPubSubType>> readings(bell, sim, "MeterReading");
  ASSERT_TRUE(eventually([&] { return w.matched() > 0 && readings.reader().matched() > 0; }));
  bell.reset();
  for (int id = 1; id <= 20; ++id) {
    gei::msg::MeterReading r;
    r.house_id(id);
    r.step(0);
    r.p_kw(id);
    ASSERT_TRUE(w.write(r));
  }
  // The consumer sleeps until all 20 have rung (or 30 s pass), then finds all 20 queued.
  const auto t0 = steady_clock::now();
  bell.waitFor(20, t0 + seconds(30));
  EXPECT_LT(steady_clock::now() - t0, seconds(30));
  const auto got = readings.takeAll();
  ASSERT_EQ(got.size(), 20u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(got[i].house_id(), i + 1);
  EXPECT_TRUE(readings.takeAll().empty());
}
