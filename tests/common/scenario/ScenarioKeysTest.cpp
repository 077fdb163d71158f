// The table of scenario keys against the loader: every key of the table is read (a bad
// value of it is an error naming it), and the table is consistent in itself.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "common/core/Error.h"
#include "common/scenario/ScenarioKeys.h"
#include "common/scenario/ScenarioLoader.h"

using namespace gei::scenario;

namespace {
const std::string kDefault = "data/scenarios/ieee123_blackstart.yaml";

bool hasRange(const ScenarioKey& k) { return !std::isnan(k.min); }

// The mapping of the default scenario that holds `k`, and the key's path in messages.
YAML::Node holder(YAML::Node root, const ScenarioKey& k, std::string& path) {
  const std::string section(k.section);
  if (section == "scenario") {
    path = "scenario";
    return root;
  }
  if (section.ends_with("[]")) {
    const auto list = section.substr(0, section.size() - 2);
    path = "scenario." + list + "[0]";
    return root[list][0];
  }
  path = "scenario." + section;
  return root[section];
}

// A value the loader must refuse for `k`: out of its range, or of the wrong kind.
YAML::Node badValue(const ScenarioKey& k) {
  if (k.type == KeyType::kIntegerList) return YAML::Load("[" + std::to_string(static_cast<int>(k.max) + 1) + "]");
  if (hasRange(k)) return YAML::Node(k.max * 2 + 1);
  if (k.type == KeyType::kSection || k.type == KeyType::kSectionList) return YAML::Node(7);
  return YAML::Load("{not: this}");
}

std::string errorWithBadValue(const ScenarioKey& k, std::string& key_path) {
  YAML::Node root = YAML::LoadFile(kDefault);
  std::string path;
  YAML::Node at = holder(root, k, path);
  at[std::string(k.key)] = badValue(k);
  key_path = path + "." + std::string(k.key);
  const auto file = std::filesystem::temp_directory_path() / "gei_scenario_keys_bad_value.yaml";
  std::ofstream(file) << YAML::Dump(root);
  std::string what;
  try {
    loadScenario(file.string());
  } catch (const gei::InputError& e) {
    what = e.what();
  }
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
  return what;
}
}  // namespace

TEST(scenario_Keys, EachKeyOnceAndEverySectionDescribed) {
  std::set<std::pair<std::string_view, std::string_view>> seen;
  std::set<std::string_view> sections;
  for (const auto& k : scenarioKeys()) {
    EXPECT_TRUE(seen.insert({k.section, k.key}).second) << k.section << "." << k.key;
    EXPECT_FALSE(k.meaning.empty()) << k.key;
    sections.insert(k.section);
  }
  for (const auto& k : scenarioKeys()) {
    if (k.type == KeyType::kSection) {
      EXPECT_TRUE(sections.count(k.key)) << k.key;
    } else if (k.type == KeyType::kSectionList) {
      EXPECT_TRUE(sections.count(std::string(k.key) + "[]")) << k.key;
    }
  }
}

TEST(scenario_Keys, OptionalNumbersHaveADefaultInTheirRange) {
  for (const auto& k : scenarioKeys()) {
    if (!hasRange(k)) continue;
    EXPECT_LE(k.min, k.max) << k.key;
    if (k.required) {
      EXPECT_TRUE(std::isnan(k.default_value)) << k.key;
    } else {
      EXPECT_GE(k.default_value, k.min) << k.key;
      EXPECT_LE(k.default_value, k.max) << k.key;
    }
  }
}

// A key in the table that the loader never reads would be accepted and ignored.
TEST(scenario_Keys, EveryKeyIsReadByTheLoader) {
  ASSERT_NO_THROW(loadScenario(kDefault));
  for (const auto& k : scenarioKeys()) {
    std::string key_path;
    const auto error = errorWithBadValue(k, key_path);
    EXPECT_NE(error.find(key_path + ":"), std::string::npos) << key_path << ": " << error;
  }
}

TEST(scenario_Keys, AKeyNotInTheTableIsALogicError) {
  EXPECT_THROW(scenarioKey("limits", "no_such_key"), std::logic_error);
  EXPECT_NO_THROW(scenarioKey("runtime", "restart_grace_s"));
}

TEST(scenario_Keys, StructDefaultsAreTheTables) {
  EXPECT_EQ(RuntimeSpec{}.restart_grace_s, 300);
  EXPECT_EQ(Limits{}.frequency_min_hz, scenarioKey("limits", "frequency_min_hz").default_value);
  EXPECT_EQ(MpcSpec{}.threads, 2);
}
