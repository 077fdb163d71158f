#pragma once
// One command-line convention for every executable: --help prints the usage on stdout and
// exits 0; a bad command line (an unknown option, a missing value) exits 2 with a message
// that names what was wrong. Header-only so that benchmarks need no library for it.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <string>

#include "common/core/ExitCode.h"

namespace gei {

// The exit code of a failed CLI11 parse; prints CLI11's message (usage for --help).
// CLI11 reports a missing subcommand before the arguments it did not recognize, so
// those are named here too: "A subcommand is required" alone hides a mistyped option.
inline int commandLineExitCode(const CLI::App& app, const CLI::ParseError& e) {
  if (app.exit(e) == 0) return kExitOk;
  const auto unrecognized = app.remaining();
  if (!unrecognized.empty() && dynamic_cast<const CLI::ExtrasError*>(&e) == nullptr) {
    std::string list;
    for (const auto& a : unrecognized) list += (list.empty() ? "" : " ") + a;
    std::cerr << std::filesystem::path(app.get_name()).filename().string() << ": not recognized: " << list << "\n";
  }
  return kExitBadInput;
}

// Parses argv into `app`; returns true to go on, false with `exit_code` set to leave.
inline bool parseCommandLine(CLI::App& app, int argc, char** argv, int& exit_code) {
  try {
    app.parse(argc, argv);
    return true;
  } catch (const CLI::ParseError& e) {
    exit_code = commandLineExitCode(app, e);
    return false;
  }
}

}  // namespace gei
