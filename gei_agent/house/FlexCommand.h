#pragma once
// `gei_agent flex (--house FILE | --draw-id ID) --at HH:MM --out R.json [--data DIR]
//                 [--seed N] [--dispatch none|lower|upper|mid] [--save-house FILE]`
// Solves one step offline for a house parameter file (JSON, see HouseParams.h), or the
// house drawn from (--seed, --draw-id) as the scenario would, from its initial state: the flexibility range (upper and lower bound problems) and the operation
// plan (minimize consumption, or track the chosen dispatch), written as JSON.
#include <string>

#include <CLI/CLI.hpp>

namespace gei::house {

struct FlexOptions {
  std::string house_file;
  std::string at_hhmm;
  std::string out_file;
  std::string data_dir = "data";
  unsigned long long seed = 1;
  std::string dispatch = "none";
  int draw_id = -1;             // >= 0: draw the house instead of reading --house
  std::string save_house_file;  // optional: write the parameters used
};

// Runs the flex command; returns a gei::ExitCode (bad input -> kExitBadInput with the
// message on stderr).
int runFlex(const FlexOptions& opt);

// Registers the subcommand; its callback stores the exit code in exit_code.
void addFlexCommand(CLI::App& app, int& exit_code);

}  // namespace gei::house
