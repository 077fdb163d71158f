#pragma once
// The `powerflow` subcommand of grid_sim:
//   grid_sim powerflow --feeder FILE.dss [--taps TAPS.csv] --out V.csv
// writes bus,phase,v_pu,angle_deg for every energized node and prints the
// iteration count and the largest mismatch. Bad input: message on stderr and
// exit_code 2; a power flow that does not converge: exit_code 1.
#include <CLI/CLI.hpp>

namespace gei::powerflow {

void addPowerflowCommand(CLI::App& app, int& exit_code);

}  // namespace gei::powerflow
