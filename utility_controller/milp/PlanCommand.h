#pragma once
// The offline mode of the controller: `plan --snapshot FILE --out PLAN.json`
// solves one black-start step from a recorded snapshot.
#include <CLI/CLI.hpp>

namespace gei::milp {

// Registers the `plan` subcommand on `app`; when it runs, `exit_code` is set to
// kExitOk, kExitBadInput (bad snapshot or options) or kExitRuntimeError.
// A fallback plan is still written (and exit code 0): it is a valid answer.
void addPlanCommand(CLI::App& app, int& exit_code);

}  // namespace gei::milp
