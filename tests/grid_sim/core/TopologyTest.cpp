#include "grid_sim/core/Topology.h"

#include <gtest/gtest.h>

#include "common/scenario/ScenarioLoader.h"

using gei::gridsim::Topology;

namespace {
const auto& scenario() {
  static const auto s = gei::scenario::loadScenario("data/scenarios/ieee123_blackstart.yaml");
  return s;
}
int block(const std::string& name) { return scenario().blockIndex(name); }
}  // namespace

TEST(gridsim_Topology, OnlyTheGfmBlocksAreEnergizedAtTheStart) {
  Topology t(scenario());
  for (size_t b = 0; b < scenario().blocks.size(); ++b) {
    const auto& n = scenario().blocks[b].name;
    EXPECT_EQ(t.blockEnergized(static_cast<int>(b)), n == "G1" || n == "G2") << n;
  }
  EXPECT_NE(t.island(block("G1")), t.island(block("G2")));
}

TEST(gridsim_Topology, EswEnergizesTheBlockIntoTheSourcesIsland) {
  Topology t(scenario());
  EXPECT_TRUE(t.closeSwitches({"S5"}).empty());  // 51r -> 51: B4
  EXPECT_TRUE(t.blockEnergized(block("B4")));
  EXPECT_EQ(t.island(block("B4")), t.island(block("G1")));
}

TEST(gridsim_Topology, EswOntoTwoEnergizedSidesIsRefused) {
  Topology t(scenario());
  t.closeSwitches({"S5", "S2", "S1"});  // G1-B4-B2-B1
  ASSERT_TRUE(t.blockEnergized(block("B1")));
  t.closeSwitches({"S13", "S12", "S11"});  // G2-B11-B9... S11 is 76-77 (B9-B8)
  // B9 is not energized yet by S12 (86-87 joins B9 and B11).
  ASSERT_TRUE(t.blockEnergized(block("B9")));
  // S8 (60,160) joins B6 and B9; energize B6 from B1 through the SSW S7 first.
  const auto refused = t.closeSwitches({"S7"});  // SSW onto a dead B6: allowed
  EXPECT_TRUE(refused.empty());
  ASSERT_TRUE(t.blockEnergized(block("B6")));
  const auto r = t.closeSwitches({"S8"});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].subject, "S8");
  EXPECT_NE(r[0].reason.find("two energized sides"), std::string::npos);
  EXPECT_FALSE(t.switchClosed(static_cast<int>(7)));
}

TEST(gridsim_Topology, ClosingBetweenTwoDeadBlocksIsRefused) {
  Topology t(scenario());
  const auto r = t.closeSwitches({"S3"});  // 23-25: B2 and B3, both dead
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NE(r[0].reason.find("without a source"), std::string::npos);
}

TEST(gridsim_Topology, TgTieOnlyWhenTheTgIsAvailable) {
  Topology t(scenario());
  t.closeSwitches({"S5", "S2", "S1"});
  auto r = t.closeSwitches({"S14"});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NE(r[0].reason.find("not available"), std::string::npos);
  t.setTgAvailable(true);
  EXPECT_TRUE(t.blockEnergized(block("TG")));
  EXPECT_FALSE(t.tgConnected());
  EXPECT_TRUE(t.closeSwitches({"S14"}).empty());
  EXPECT_TRUE(t.tgConnected());
  EXPECT_EQ(t.island(block("TG")), t.island(block("B4")));
}

TEST(gridsim_Topology, HousesArePickedUpOnlyInsideEnergizedBlocks) {
  Topology t(scenario());
  auto r = t.pickUp({38});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(t.houseServed(38));
  t.closeSwitches({"S5"});
  EXPECT_TRUE(t.pickUp({38, 12345}).size() == 1);  // the unknown house is refused
  EXPECT_TRUE(t.houseServed(38));
}

TEST(gridsim_Topology, SyncCheckCanRefuseAnSswBetweenIslands) {
  Topology t(scenario());
  t.closeSwitches({"S5", "S2", "S1", "S13", "S12", "S11"});
  // Energize B6 from G2's side: S8 (60,160) from B9.
  ASSERT_TRUE(t.closeSwitches({"S8"}).empty());
  ASSERT_NE(t.island(block("B1")), t.island(block("B6")));
  auto r = t.closeSwitches({"S7"}, [](int) { return std::string("frequency difference 0.5 Hz > 0.3 Hz"); });
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NE(r[0].reason.find("0.5 Hz"), std::string::npos);
  EXPECT_TRUE(t.closeSwitches({"S7"}, [](int) { return std::string(); }).empty());
  EXPECT_EQ(t.island(block("B1")), t.island(block("B6")));
  EXPECT_EQ(t.island(block("G1")), t.island(block("G2")));
}

// A GFM whose battery reaches its floor trips: its island goes dark, its houses are
// unserved, its switches open; the other GFM's island is untouched.
TEST(gridsim_Topology, ATrippedGfmBlacksOutItsIslandAndItsHouses) {
  Topology t(scenario());
  ASSERT_TRUE(t.closeSwitches({"S5", "S13"}).empty());  // G1-B4, G2-B11
  int in_b4 = -1, in_b11 = -1;
  for (const auto& h : scenario().houses) {
    if (h.block == block("B4") && in_b4 < 0) in_b4 = h.id;
    if (h.block == block("B11") && in_b11 < 0) in_b11 = h.id;
  }
  ASSERT_GE(in_b4, 0);
  ASSERT_GE(in_b11, 0);
  EXPECT_TRUE(t.pickUp({in_b4, in_b11}).empty());
  int g1 = -1;
  for (size_t g = 0; g < scenario().gfms.size(); ++g)
    if (scenario().gfms[g].block == block("G1")) g1 = static_cast<int>(g);
  ASSERT_GE(g1, 0);
  const auto opened = t.tripGfm(g1);
  EXPECT_TRUE(t.gfmTripped(g1));
  // The dark island's switch opens; the live island's stays closed.
  EXPECT_EQ(opened, std::vector<std::string>{"S5"});
  EXPECT_FALSE(t.switchClosed(t.switchIndex("S5")));
  EXPECT_TRUE(t.switchClosed(t.switchIndex("S13")));
  EXPECT_FALSE(t.blockEnergized(block("G1")));
  EXPECT_FALSE(t.blockEnergized(block("B4")));
  EXPECT_FALSE(t.houseServed(in_b4));
  EXPECT_TRUE(t.blockEnergized(block("B11")));
  EXPECT_TRUE(t.houseServed(in_b11));
  // Its houses cannot be picked up again while the island is dark.
  EXPECT_EQ(t.pickUp({in_b4}).size(), 1u);
}
