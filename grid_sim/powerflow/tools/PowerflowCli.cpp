// Stand-alone runner of the `powerflow` subcommand (grid_sim's main registers
// the same function): powerflow_cli powerflow --feeder F.dss [--taps T.csv] --out V.csv
#include <CLI/CLI.hpp>

#include "common/core/CommandLine.h"
#include "common/core/ExitCode.h"
#include "grid_sim/powerflow/PowerflowCommand.h"

int main(int argc, char** argv) {
  CLI::App app{"IEEE-feeder AC power flow"};
  int exit_code = gei::kExitOk;
  gei::powerflow::addPowerflowCommand(app, exit_code);
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return gei::commandLineExitCode(app, e);
  }
  return exit_code;
}
