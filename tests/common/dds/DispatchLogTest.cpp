// The recorder's copy of a step's dispatches: packed in chunks and unpacked unchanged, and
// the largest chunk (64 houses, 48 intervals) goes through a synchronous writer over real
// DDS (a synchronous writer cannot fragment: a chunk must fit one datagram).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

#include "common/dds/DispatchLog.h"
#include "common/dds/Endpoints.h"
#include "idl/GeiTopicsPubSubTypes.h"

using namespace std::chrono;
using gei::msg::DispatchSignal;

namespace {
constexpr int kDomain = 146;
const std::string kQos = "data/dds/gei_qos.xml";

std::vector<DispatchSignal> dispatches(int houses, int step, int horizon) {
  std::vector<DispatchSignal> out;
  for (int h = 0; h < houses; ++h) {
    DispatchSignal d;
    d.house_id(1000 + h);
    d.step(step);
    d.served(h % 3 != 0);
    std::vector<double> p;
    for (int j = 0; j < horizon; ++j) p.push_back(0.1 * h + 0.001 * j);
    d.p_ref_kw(p);
    out.push_back(d);
  }
  return out;
}
}  // namespace

TEST(dds_DispatchLog, ChunksHoldEveryDispatchOnceAndUnpackUnchanged) {
  const auto sent = dispatches(150, 7, 12);
  const auto chunks = gei::dds::packDispatchLog(7, sent);
  ASSERT_EQ(chunks.size(), 3u);
  std::vector<DispatchSignal> back;
  for (size_t c = 0; c < chunks.size(); ++c) {
    EXPECT_EQ(chunks[c].chunk(), static_cast<int>(c));
    EXPECT_EQ(chunks[c].chunks(), 3);
    EXPECT_LE(chunks[c].dispatches().size(), gei::dds::kDispatchLogChunk);
    for (auto& d : gei::dds::unpackDispatchLog(chunks[c])) back.push_back(d);
  }
  ASSERT_EQ(back.size(), sent.size());
  for (size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(back[i], sent[i]) << "house " << sent[i].house_id();
  // No house: one empty chunk, so that the recorder still hears the step.
  const auto none = gei::dds::packDispatchLog(3, {});
  ASSERT_EQ(none.size(), 1u);
  EXPECT_TRUE(none[0].dispatches().empty());
}

TEST(dds_DispatchLog, AFullChunkGoesThroughTheSynchronousWriter) {
  gei::dds::Participant utility({kDomain, "utility", kQos});
  gei::dds::Participant sim({kDomain, "grid_sim", kQos});
  gei::dds::Writer<gei::msg::DispatchLogPubSubType> out(utility, "DispatchLog");
  gei::dds::Reader<gei::msg::DispatchLogPubSubType> in(sim, "DispatchLog");
  const auto end = steady_clock::now() + seconds(15);
  while (out.matched() < 1 && steady_clock::now() < end) std::this_thread::sleep_for(milliseconds(20));
  ASSERT_EQ(out.matched(), 1);
  const auto chunks = gei::dds::packDispatchLog(2, dispatches(128, 2, 48));
  ASSERT_EQ(chunks.size(), 2u);
  for (const auto& c : chunks) ASSERT_TRUE(out.write(c));
  std::vector<gei::msg::DispatchLog> got;
  while (got.size() < chunks.size() && steady_clock::now() < end + seconds(15)) {
    for (auto& s : in.takeAll()) got.push_back(s);
    std::this_thread::sleep_for(milliseconds(20));
  }
  ASSERT_EQ(got.size(), chunks.size());
  for (size_t c = 0; c < chunks.size(); ++c) EXPECT_EQ(got[c], chunks[c]);
}
