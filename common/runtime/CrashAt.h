#pragma once
// The --crash-at K:PHASE option of the three processes (fault injection: the process kills
// itself with SIGKILL at step K, in that phase, so that a test knows where it died).
#include <CLI/CLI.hpp>

#include <map>
#include <string>

namespace gei::runtime {

struct CrashPoint {
  int step = -1;  // -1: never
  int phase = 0;  // the value `phases` gives the name
};

// Throws CLI::ValidationError naming the option, the text and what was expected.
inline CrashPoint parseCrashAt(const std::string& text, const std::map<std::string, int>& phases) {
  std::string names;
  for (const auto& [name, _] : phases) names += (names.empty() ? "K:" : " or K:") + name;
  const auto colon = text.find(':');
  CrashPoint c;
  size_t used = 0;
  try {
    c.step = std::stoi(text.substr(0, colon), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const auto phase = colon == std::string::npos ? phases.end() : phases.find(text.substr(colon + 1));
  if (used == 0 || used != colon || c.step < 0 || phase == phases.end())
    throw CLI::ValidationError("--crash-at", "'" + text + "': expected " + names + " with K >= 0");
  c.phase = phase->second;
  return c;
}

}  // namespace gei::runtime
