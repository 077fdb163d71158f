#include "utility_controller/milp/PlanCommand.h"

#include <iostream>
#include <memory>
#include <string>

#include "common/core/Error.h"
#include "common/core/ExitCode.h"
#include "utility_controller/milp/BlackStartJson.h"
#include "utility_controller/milp/BlackStartPlanner.h"

namespace gei::milp {

namespace {
struct PlanArgs {
  std::string snapshot, out, previous;
  double time_limit_s = -1.0, rel_gap = -1.0;
  bool full_model = false;
  int threads = -1;
};
}  // namespace

void addPlanCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand("plan", "solve one black-start MILP step from a snapshot");
  cmd->add_option("--snapshot", args->snapshot, "snapshot JSON (state and ranges)")->required();
  cmd->add_option("--out", args->out, "where to write the plan JSON")->required();
  cmd->add_option("--previous", args->previous, "previous plan JSON, for a warm start");
  cmd->add_option("--time-limit", args->time_limit_s, "seconds (overrides the snapshot)");
  cmd->add_option("--gap", args->rel_gap, "relative gap (overrides the snapshot)");
  cmd->add_option("--threads", args->threads, "CBC threads (overrides the snapshot)");
  cmd->add_flag("--full-model", args->full_model,
                "solve the full MILP only (no block-level first pass), e.g. to compare the two");
  cmd->callback([args, &exit_code]() {
    try {
      BlackStartInput in = readSnapshot(args->snapshot);
      if (args->time_limit_s > 0) in.options.time_limit_s = args->time_limit_s;
      if (args->rel_gap >= 0) in.options.rel_gap = args->rel_gap;
      if (args->threads > 0) in.options.threads = args->threads;
      if (args->full_model) in.options.block_first = false;
      std::unique_ptr<BlackStartPlan> previous;
      if (!args->previous.empty()) previous = std::make_unique<BlackStartPlan>(readPlan(args->previous));
      const StepResult r = planStep(in, previous.get());
      for (const auto& line : r.log) std::cout << line << "\n";
      writePlan(args->out, r.plan);
      std::cout << "plan (" << r.plan.status << ", served " << r.plan.servedEnergyKwh() << " kWh) written to "
                << args->out << "\n";
      exit_code = kExitOk;
    } catch (const InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      exit_code = kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      exit_code = kExitRuntimeError;
    }
  });
}

}  // namespace gei::milp
