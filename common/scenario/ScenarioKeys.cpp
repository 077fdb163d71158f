#include "common/scenario/ScenarioKeys.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace gei::scenario {

namespace {

std::string numberText(double v) {
  char b[32];
  if (v == std::floor(v) && std::fabs(v) < 1e15)
    std::snprintf(b, sizeof b, "%.0f", v);
  else
    std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string typeText(KeyType t) {
  switch (t) {
    case KeyType::kText:
      return "text";
    case KeyType::kInteger:
      return "integer";
    case KeyType::kNumber:
      return "number";
    case KeyType::kClock:
      return "clock HH:MM";
    case KeyType::kTextList:
      return "list of texts";
    case KeyType::kIntegerList:
      return "list of integers";
    case KeyType::kSection:
      return "mapping";
    case KeyType::kSectionList:
      return "list of mappings";
  }
  return "?";
}

std::string defaultText(const ScenarioKey& k) {
  if (k.required) return "required";
  if (!std::isnan(k.default_value)) return numberText(k.default_value);
  return std::string(k.default_text);
}

std::string allowedText(const ScenarioKey& k) {
  if (!k.choices.empty()) return std::string(k.choices);
  if (std::isnan(k.min)) return "";
  const auto range = numberText(k.min) + " to " + numberText(k.max);
  return k.type == KeyType::kIntegerList ? "each " + range : range;
}

std::string heading(std::string_view section) {
  if (section == "scenario") return "Top level";
  if (section.ends_with("[]"))
    return "`" + std::string(section.substr(0, section.size() - 2)) + "`: each item of the list";
  return "`" + std::string(section) + "`";
}

std::vector<std::string_view> sectionsInOrder() {
  std::vector<std::string_view> out;
  for (const auto& k : kScenarioKeys)
    if (out.empty() || out.back() != k.section) out.push_back(k.section);
  return out;
}

std::string sectionTable(std::string_view section) {
  std::string md = "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& k : kScenarioKeys) {
    if (k.section != section) continue;
    md += "| `" + std::string(k.key) + "` | " + typeText(k.type) + " | " + std::string(k.unit) + " | " +
          defaultText(k) + " | " + allowedText(k) + " | " + std::string(k.meaning) + " |\n";
  }
  return md;
}

// What validateScenario checks across keys (ScenarioLoader.cpp).
constexpr const char* kBetweenKeys =
    "- `end` after `start`, and `end - start` a whole number of `dt_s`; `transmission_grid.returns_at` at or\n"
    "  after `start`.\n"
    "- `limits.frequency_min_hz` below `limits.frequency_max_hz`; each GFM's `soc_min` below its `soc_initial`.\n"
    "- With `controller: mpc`, `runtime.plan_deadline_s` at least `mpc.time_limit_s + 5`.\n"
    "- A bus is in one block at most; the TG's, every GFM's, PV's and house's bus and both buses of every\n"
    "  switch are in a block, a switch's two buses in different blocks.\n"
    "- Names unique: block names, switch names, GFM and PV names together; house ids unique.\n"
    "- At least one block, one GFM and one house; at most 512 houses.\n";

}  // namespace

std::span<const ScenarioKey> scenarioKeys() { return kScenarioKeys; }

const ScenarioKey& scenarioKey(std::string_view section, std::string_view key) {
  for (const auto& k : kScenarioKeys)
    if (k.section == section && k.key == key) return k;
  throw std::logic_error("scenario key " + std::string(section) + "." + std::string(key) +
                         " is read but not in kScenarioKeys (common/scenario/ScenarioKeys.h)");
}

std::string scenarioReferenceMarkdown() {
  std::string md =
      "# Scenario file reference\n\n"
      "<!-- Printed by `build/bin/scenario_keys > docs/scenario.md` from the table the loader\n"
      "     takes its keys, ranges and defaults from (common/scenario/ScenarioKeys.h); the test\n"
      "     scenario_reference fails when this file differs from it. -->\n\n"
      "A scenario is one YAML file; `data/scenarios/ieee123_blackstart.yaml` is the default run's. A key\n"
      "that is not listed here is an error, and so is a number outside its allowed range (inclusive);\n"
      "every error names the file, the key and what was expected, and the line when it is one key's.\n"
      "Paths are relative to the scenario file; times are clock times of the scenario day. Every\n"
      "process stops with exit code 2 on a bad scenario.\n";
  for (const auto section : sectionsInOrder()) md += "\n## " + heading(section) + "\n\n" + sectionTable(section);
  md += "\n## Between keys\n\n";
  md += kBetweenKeys;
  return md;
}

}  // namespace gei::scenario
