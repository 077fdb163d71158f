// A lost datagram is repaired under the project's QoS (data/dds/gei_qos.xml: no positive
// ACKs, no heartbeat piggybacked on the data): the lockstep writes one sample per writer
// and then waits, so a lost sample must come back by the writer's periodic heartbeat, well
// inside the barrier deadline, or the step would stall and a house be declared missing.
//
// The writer's participant sends through Fast DDS's test transport, which drops the first
// transmission of chosen user samples; in-process delivery is switched off so that the
// samples really cross UDP (by default Fast DDS hands them over in memory between two
// participants of one process, and nothing could be lost).
#include <gtest/gtest.h>

#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "common/dds/ClockPartitions.h"
#include "common/dds/Endpoints.h"
#include "idl/GeiTopicsPubSubTypes.h"

using namespace std::chrono;

namespace {
constexpr int kDomain = 137;
const std::string kQos = "data/dds/gei_qos.xml";
// Every barrier deadline of the default scenario is at least this long (phase_deadline_s).
constexpr auto kBarrierDeadline = seconds(60);

// Switches Fast DDS's in-process delivery off for the life of the test.
class OverUdpOnly {
 public:
  OverUdpOnly() {
    using eprosima::fastrtps::xmlparser::XMLProfileManager;
    saved_ = XMLProfileManager::library_settings();
    auto settings = saved_;
    settings.intraprocess_delivery = eprosima::fastrtps::IntraprocessDeliveryType::INTRAPROCESS_OFF;
    XMLProfileManager::library_settings(settings);
  }
  ~OverUdpOnly() { eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(saved_); }

 private:
  eprosima::fastrtps::LibrarySettingsAttributes saved_;
};

// Drops the first transmission of the given sequence numbers of every user writer (the
// built-in discovery and liveliness writers are left alone); repairs pass.
class FirstSendDropper {
 public:
  explicit FirstSendDropper(std::set<uint32_t> sequence_numbers) : to_drop_(std::move(sequence_numbers)) {}

  std::shared_ptr<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor> transport() {
    auto t = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
    t->drop_data_messages_filter_ = [this](eprosima::fastrtps::rtps::CDRMessage_t& msg) { return shouldDrop(msg); };
    return t;
  }
  int dropped() const { return dropped_.load(); }

 private:
  // `msg.pos` is at a DATA submessage's body: extraFlags(2) octetsToInlineQos(2)
  // readerId(4) writerId(4) writerSN(high 4, low 4).
  bool shouldDrop(eprosima::fastrtps::rtps::CDRMessage_t& msg) {
    if (msg.pos + 20 > msg.length) return false;
    const uint8_t* body = msg.buffer + msg.pos;
    const uint8_t writer_kind = body[11];
    if ((writer_kind & 0xC0) != 0) return false;  // built-in or vendor entity
    if (msg.msg_endian != eprosima::fastrtps::rtps::LITTLEEND) return false;
    uint32_t sn_low = 0;
    std::memcpy(&sn_low, body + 16, 4);
    if (to_drop_.count(sn_low) == 0) return false;
    const uint32_t writer_key = (uint32_t{body[8]} << 16) | (uint32_t{body[9]} << 8) | body[10];
    std::lock_guard<std::mutex> lock(mutex_);
    if (!sent_once_[writer_key].insert(sn_low).second) return false;  // the repair
    ++dropped_;
    return true;
  }

  std::set<uint32_t> to_drop_;
  std::mutex mutex_;
  std::map<uint32_t, std::set<uint32_t>> sent_once_;
  std::atomic<int> dropped_{0};
};

template <class Pred>
bool eventually(Pred pred, steady_clock::duration timeout) {
  const auto end = steady_clock::now() + timeout;
  while (steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return pred();
}

// Steps 1..n, written one at a time the way the lockstep writes them: each waits for the
// previous to arrive. The samples with sequence numbers `lost` lose their first send.
// Returns the steps received in order and the longest wait for one.
template <class ReaderT, class Write>
std::pair<std::vector<int>, milliseconds> writeStepsAndWait(ReaderT& reader, const Write& write, int n) {
  std::mutex m;
  std::vector<int> got;
  reader.onSamples([&](auto samples) {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& s : samples) got.push_back(s.step());
  });
  milliseconds longest{0};
  for (int step = 1; step <= n; ++step) {
    const auto t0 = steady_clock::now();
    EXPECT_TRUE(write(step));
    const bool arrived = eventually(
        [&] {
          std::lock_guard<std::mutex> lock(m);
          return !got.empty() && got.back() == step;
        },
        kBarrierDeadline);
    longest = std::max(longest, duration_cast<milliseconds>(steady_clock::now() - t0));
    if (!arrived) {
      ADD_FAILURE() << "step " << step << " did not arrive within the barrier deadline";
      break;
    }
  }
  std::lock_guard<std::mutex> lock(m);
  return {got, longest};
}

std::vector<int> steps(int n) {
  std::vector<int> v;
  for (int i = 1; i <= n; ++i) v.push_back(i);
  return v;
}
}  // namespace

// The SimClock (KEEP_LAST 1, houses' partition): grid_sim's call to a phase.
TEST(dds_LossRepair, LostClockSampleIsRepairedBeforeTheBarrierDeadline) {
  OverUdpOnly udp;
  FirstSendDropper dropper({2, 5});
  gei::dds::ParticipantOptions sim_options{kDomain, "grid_sim", kQos, dropper.transport()};
  gei::dds::Participant sim(sim_options);
  gei::dds::Participant house({kDomain, "house_1", kQos});
  const auto in_houses = gei::dds::EndpointOptions::inPartition(gei::dds::kHouseClockPartition);
  gei::dds::Writer<gei::msg::SimClockPubSubType> clock(sim, "SimClock", in_houses);
  gei::dds::Reader<gei::msg::SimClockPubSubType> heard(house, "SimClock", in_houses);
  ASSERT_TRUE(eventually([&] { return clock.matched() > 0 && heard.matched() > 0; }, seconds(20)));

  const auto [got, longest] = writeStepsAndWait(
      heard,
      [&](int step) {
        gei::msg::SimClock c;
        c.step(step);
        c.phase(2);
        return clock.write(c);
      },
      6);
  EXPECT_EQ(got, steps(6));
  EXPECT_EQ(dropper.dropped(), 2);  // the loss really happened, and was repaired
  std::cout << "SimClock: 2 of 6 first sends lost, longest wait " << longest.count() << " ms\n";
}

// MeterStatus on a house's own topic (asynchronous writer): grid_sim's go-ahead for phase 4.
TEST(dds_LossRepair, LostMeterStatusIsRepairedBeforeTheBarrierDeadline) {
  OverUdpOnly udp;
  FirstSendDropper dropper({3});
  gei::dds::ParticipantOptions sim_options{kDomain + 1, "grid_sim", kQos, dropper.transport()};
  gei::dds::Participant sim(sim_options);
  gei::dds::Participant house({kDomain + 1, "house_4", kQos});
  gei::dds::HouseWriter<gei::msg::MeterStatusPubSubType> status(sim, "MeterStatus", {4});
  gei::dds::HouseReader<gei::msg::MeterStatusPubSubType> mine(house, "MeterStatus", 4);
  ASSERT_TRUE(eventually([&] { return status.matched() > 0 && mine.matched() > 0; }, seconds(20)));

  const auto [got, longest] = writeStepsAndWait(
      mine,
      [&](int step) {
        gei::msg::MeterStatus s;
        s.house_id(4);
        s.step(step);
        s.energized(true);
        s.voltage_pu(1.0);
        return status.write(s);
      },
      4);
  EXPECT_EQ(got, steps(4));
  EXPECT_EQ(dropper.dropped(), 1);
  std::cout << "MeterStatus: 1 of 4 first sends lost, longest wait " << longest.count() << " ms\n";
}

// A house's FlexibilityRange to the utility (the house is the lossy side here).
TEST(dds_LossRepair, LostRangeFromAHouseIsRepairedBeforeTheBarrierDeadline) {
  OverUdpOnly udp;
  FirstSendDropper dropper({1, 2});
  gei::dds::ParticipantOptions house_options{kDomain + 2, "house_9", kQos, dropper.transport()};
  gei::dds::Participant house(house_options);
  gei::dds::Participant utility({kDomain + 2, "utility", kQos});
  gei::dds::Writer<gei::msg::FlexibilityRangePubSubType> range(house, "FlexibilityRange");
  gei::dds::Reader<gei::msg::FlexibilityRangePubSubType> ranges(utility, "FlexibilityRange");
  ASSERT_TRUE(eventually([&] { return range.matched() > 0 && ranges.matched() > 0; }, seconds(20)));

  const auto [got, longest] = writeStepsAndWait(
      ranges,
      [&](int step) {
        gei::msg::FlexibilityRange r;
        r.house_id(9);
        r.step(step);
        r.lower_kw(std::vector<double>(12, 0.5));
        r.upper_kw(std::vector<double>(12, 2.5));
        return range.write(r);
      },
      3);
  EXPECT_EQ(got, steps(3));
  EXPECT_EQ(dropper.dropped(), 2);
  std::cout << "FlexibilityRange: 2 of 3 first sends lost, longest wait " << longest.count() << " ms\n";
}
