#include "common/scenario/ScenarioLoader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "common/core/Error.h"

using gei::InputError;
using gei::scenario::loadScenario;

namespace {
const std::string kDefault = "data/scenarios/ieee123_blackstart.yaml";

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Writes a modified copy of the default scenario next to it (so relative paths hold).
std::string variant(const std::string& name, const std::string& from, const std::string& to) {
  auto text = readAll(kDefault);
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  text.replace(pos, from.size(), to);
  const auto path = std::filesystem::temp_directory_path() / ("gei_scenario_" + name + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

// The loader's error for the file, which is then removed (the variants are scratch).
std::string errorOf(const std::string& path) {
  std::string what;
  try {
    loadScenario(path);
  } catch (const InputError& e) {
    what = e.what();
  }
  std::error_code ignored;
  if (path.rfind(std::filesystem::temp_directory_path().string(), 0) == 0) std::filesystem::remove(path, ignored);
  return what;
}
}  // namespace

TEST(scenario_Loader, DefaultScenarioIsThePapersCase) {
  const auto s = loadScenario(kDefault);
  EXPECT_EQ(s.steps(), 16);
  EXPECT_EQ(s.horizon, 12);
  EXPECT_EQ(s.dt_s, 900);
  EXPECT_EQ(s.houses.size(), 85u);
  EXPECT_EQ(s.switches.size(), 14u);
  EXPECT_EQ(s.gfms.size(), 2u);
  EXPECT_EQ(s.pvs.size(), 8u);
  EXPECT_EQ(gei::formatClock(s.tg.returns_at_s), "11:45");
  // S7 joins B1 and B6, S14 the feeder (B1) and the TG.
  const auto& s7 = s.switches[6];
  EXPECT_EQ(s7.name, "S7");
  EXPECT_EQ(s.blocks[s7.block_a].name, "B1");
  EXPECT_EQ(s.blocks[s7.block_b].name, "B6");
  EXPECT_EQ(s.blocks[s.gfms[0].block].name, "G1");
  EXPECT_EQ(s.blocks[s.house(38)->block].name, "B4");
  EXPECT_TRUE(std::filesystem::exists(s.profiles_dir + "/weather"));
}

TEST(scenario_Loader, GeiSelectionIsSeededAndNested) {
  auto s = loadScenario(kDefault);
  s.gei_penetration_pct = 15;
  const auto low = gei::scenario::geiHouses(s);
  s.gei_penetration_pct = 50;
  const auto mid = gei::scenario::geiHouses(s);
  EXPECT_EQ(low.size(), 13u);  // round(0.15 * 85)
  EXPECT_EQ(mid.size(), 43u);
  for (int id : low) EXPECT_TRUE(std::binary_search(mid.begin(), mid.end(), id));
  s.seed = 2;
  EXPECT_NE(gei::scenario::geiHouses(s), mid);
}

TEST(scenario_Loader, UnknownKeyNamesFileLineAndField) {
  const auto path = variant("unknown_key", "horizon: 12", "horizon: 12\nhorizn: 3");
  const auto e = errorOf(path);
  EXPECT_NE(e.find(path), std::string::npos) << e;
  EXPECT_NE(e.find("scenario.horizn"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_TRUE(std::regex_search(e, std::regex(":[0-9]+: "))) << e;
}

TEST(scenario_Loader, OutOfRangeNumberSaysWhatWasExpected) {
  const auto e = errorOf(variant("bad_dt", "dt_s: 900", "dt_s: -5"));
  EXPECT_NE(e.find("scenario.dt_s"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number in [60, 3600]"), std::string::npos) << e;
}

TEST(scenario_Loader, WrongTypeAndBadClockAreErrors) {
  EXPECT_NE(errorOf(variant("bad_type", "seed: 1", "seed: [1, 2]")).find("scenario.seed: expected an integer"),
            std::string::npos);
  EXPECT_NE(errorOf(variant("bad_clock", "returns_at: \"11:45\"", "returns_at: \"25:99\"")).find("HH:MM"),
            std::string::npos);
}

TEST(scenario_Loader, InconsistentScenariosAreRejected) {
  // A house on a bus that is in no block.
  EXPECT_NE(errorOf(variant("bad_house", "{id: 38, bus: \"38\"", "{id: 38, bus: \"nowhere\"")).find("is in no block"),
            std::string::npos);
  // A switch whose two ends are in the same block.
  EXPECT_NE(errorOf(variant("bad_switch", "from: \"13\", to: \"18\"", "from: \"13\", to: \"14\"")).find("different blocks"),
            std::string::npos);
  // A bus listed in two blocks.
  EXPECT_NE(errorOf(variant("dup_bus", "buses: [\"18\",", "buses: [\"17\", \"18\",")).find("already in block"),
            std::string::npos);
  // A repeated house id.
  EXPECT_NE(errorOf(variant("dup_house", "{id: 50,", "{id: 38,")).find("repeated"), std::string::npos);
}

TEST(scenario_Loader, MissingOrMalformedFile) {
  EXPECT_NE(errorOf("/nonexistent/s.yaml").find("cannot open"), std::string::npos);
  const auto path = std::filesystem::temp_directory_path() / "gei_scenario_malformed.yaml";
  std::ofstream(path) << "name: [unclosed\n";
  EXPECT_NE(errorOf(path.string()).find("not valid YAML"), std::string::npos);
}
