#include <gtest/gtest.h>

#include <algorithm>

#include "common/core/Error.h"
#include "common/feeder/BusBlocks.h"
#include "common/feeder/DssParser.h"

using namespace gei::feeder;

namespace {

std::vector<std::string> range(int a, int b, std::vector<std::string> extra = {}) {
  for (int i = a; i <= b; ++i) extra.push_back(std::to_string(i));
  return extra;
}

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

const std::vector<std::string> kSwitches = {"s1", "s2", "s3", "s4", "s5", "s6", "s7",
                                            "s8", "s9", "s10", "s11", "s12", "s13", "s14"};

// DESIGN.md, "The modified IEEE 123-bus case".
std::vector<std::pair<std::string, std::vector<std::string>>> designBlocks() {
  return {{"B1", range(1, 17, {"34", "149", "150r", "9r"})},
          {"B2", range(18, 24)},
          {"B3", range(25, 33, {"250", "25r"})},
          {"B4", range(35, 51, {"135", "151"})},
          {"B5", range(62, 66)},
          {"B6", range(52, 61, {"152", "61s", "610"})},
          {"B7", range(101, 114, {"197", "300"})},
          {"B8", range(77, 85)},
          {"B9", range(67, 76, {"86", "97", "160", "160r"})},
          {"B10", range(98, 100, {"450"})},
          {"B11", range(87, 96)}};
}

}  // namespace

TEST(feeder_blocks, BlackstartBlocksEqualDesign) {
  FeederModel m = loadDss("data/ieee123/ieee123_blackstart.dss");
  BlockPartition p = computeBusBlocks(m, kSwitches);
  labelBlocks(m, p, designBlocks());
  // 11 feeder blocks plus the two BESS buses and the TG side.
  EXPECT_EQ(p.blocks.size(), 14u);
  for (const auto& [label, members] : designBlocks()) {
    auto it = std::find_if(p.blocks.begin(), p.blocks.end(), [&](const BusBlock& b) { return b.label == label; });
    ASSERT_NE(it, p.blocks.end()) << label;
    EXPECT_EQ(sorted(it->buses), sorted(members)) << label;
  }
  std::vector<std::vector<std::string>> rest;
  for (const auto& b : p.blocks)
    if (b.label.empty()) rest.push_back(sorted(b.buses));
  std::sort(rest.begin(), rest.end());
  EXPECT_EQ(rest, (std::vector<std::vector<std::string>>{{"150", "sourcebus"}, {"51r"}, {"89r"}}));
}

TEST(feeder_blocks, BoundingSwitchesAndLoadBuses) {
  FeederModel m = loadDss("data/ieee123/ieee123_blackstart.dss");
  BlockPartition p = computeBusBlocks(m, kSwitches);
  labelBlocks(m, p, designBlocks());
  auto block = [&](const std::string& l) {
    return *std::find_if(p.blocks.begin(), p.blocks.end(), [&](const BusBlock& b) { return b.label == l; });
  };
  EXPECT_EQ(block("B1").switches, (std::vector<std::string>{"s1", "s7", "s14"}));
  EXPECT_EQ(block("B4").switches, (std::vector<std::string>{"s2", "s4", "s5"}));
  EXPECT_EQ(block("B9").switches, (std::vector<std::string>{"s8", "s9", "s10", "s11", "s12"}));
  EXPECT_EQ(block("B11").switches, (std::vector<std::string>{"s12", "s13"}));
  // B5 {62-66}: loads at 62, 63, 64, 65, 66 in the IEEE data.
  EXPECT_EQ(block("B5").load_buses, (std::vector<std::string>{"62", "63", "64", "65", "66"}));
  size_t houses = 0;
  for (const auto& b : p.blocks) houses += b.load_buses.size();
  EXPECT_EQ(houses, 85u);  // 85 spot-load buses in the IEEE 123 feeder
}

TEST(feeder_blocks, UnknownSwitchIsAnError) {
  FeederModel m = loadDss("data/ieee123/ieee123_blackstart.dss");
  EXPECT_THROW(computeBusBlocks(m, {"s99"}), gei::InputError);
  BlockPartition p = computeBusBlocks(m, kSwitches);
  EXPECT_THROW(labelBlocks(m, p, {{"X", {"1", "18"}}}), gei::InputError);  // two blocks
}
