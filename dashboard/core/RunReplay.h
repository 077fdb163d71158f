#pragma once
// A finished (or interrupted) run read back from the files grid_sim's recorder wrote, as
// the steps the dashboard shows: blocks.csv, switches.csv, gfm.csv, GridState.csv and
// GridEvents.csv are needed; ControlPlan.csv, houses.csv, SimClock.csv and summary.json
// are read when present.
#include <filesystem>
#include <string>
#include <vector>

#include "common/scenario/Scenario.h"
#include "dashboard/core/StepView.h"

namespace gei::dashboard {

struct ReplayRun {
  std::vector<StepView> steps;  // oldest first
  bool finished = false;        // the final clock (phase 0) was recorded
  std::string scenario_name;    // summary.json's "scenario" ("" without one)
};

// The files a replay needs that `dir` lacks (empty: none missing).
std::vector<std::string> missingRunFiles(const std::filesystem::path& dir);

// Throws InputError naming the file and line (or the missing files) when the folder
// cannot be read as a run; a run of another scenario than `s` (other blocks or
// switches) is an InputError too.
ReplayRun loadRun(const std::filesystem::path& dir, const scenario::Scenario& s);

// The "scenario" name in DIR/summary.json ("" when absent or unreadable).
std::string runScenarioName(const std::filesystem::path& dir);

// One CSV line split into fields (RFC 4180 quotes, as io::CsvWriter writes them).
std::vector<std::string> splitCsvLine(const std::string& line);

}  // namespace gei::dashboard
