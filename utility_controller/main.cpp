// utility_controller: the utility's black-start controller.
//   utility_controller run --scenario S [--controller greedy|mpc] [--domain D] [--out DIR]
//   utility_controller plan --snapshot FILE --out PLAN.json   (one MPC step offline)
#include <CLI/CLI.hpp>

#include <algorithm>

#include "common/core/Error.h"
#include "common/core/CommandLine.h"
#include "common/core/ExitCode.h"
#include "common/runtime/CrashAt.h"
#include "common/runtime/Node.h"
#include "common/scenario/ScenarioLoader.h"
#include "common/profiles/DayProfiles.h"
#include "utility_controller/app/ControllerApp.h"
#include "utility_controller/greedy/GreedyPolicy.h"
#include "utility_controller/milp/PlanCommand.h"
#include "utility_controller/mpc/MpcPolicy.h"

int main(int argc, char** argv) {
  CLI::App app{"utility_controller: black-start MPC (or the greedy baseline) of the utility"};
  app.require_subcommand(1);
  gei::runtime::NodeOptions node;
  std::string controller;
  auto* run = app.add_subcommand("run", "run the controller in the lockstep co-simulation");
  gei::runtime::addNodeOptions(*run, node);
  run->add_option("--controller", controller, "greedy or mpc (default: the scenario's)")
      ->check(CLI::IsMember({"greedy", "mpc"}));
  gei::mpc::MpcOptions mpc_options;
  mpc_options.time_limit_s = -1;  // unset: the scenario's
  mpc_options.rel_gap = -1;
  bool write_snapshots = false;
  run->add_option("--mpc-time-limit", mpc_options.time_limit_s, "CBC time limit per step, s (incumbent kept)")
      ->check(CLI::Range(0.1, 3600.0));
  run->add_option("--mpc-gap", mpc_options.rel_gap, "CBC relative gap")->check(CLI::Range(0.0, 1.0));
  run->add_flag("--snapshots", write_snapshots, "write each step's MILP input to OUT/snapshots/ (for `plan`)");
  gei::controller::ControllerFaults faults;
  std::string crash_at;
  run->add_option("--crash-at", crash_at,
                  "K:plan, K:ranges or K:operation: kill -9 itself at step K before planning, or on that phase's "
                  "clock (fault injection)");
  bool resume = false;  // a restart goes on from OUT/utility.state whenever it is there
  run->add_flag("--resume", resume, "a restart: go on from OUT/utility.state (also without this flag when the file is "
                                    "there), joining once the dead process's 10 s DDS lease has run out");
  int plan_exit_code = gei::kExitOk;
  gei::milp::addPlanCommand(app, plan_exit_code);
  try {
    app.parse(argc, argv);
    if (!crash_at.empty()) {
      const auto c = gei::runtime::parseCrashAt(crash_at, {{"ranges", 2}, {"plan", 3}, {"operation", 4}});
      faults.crash_step = c.step;
      faults.crash_phase = c.phase;
    }
    faults.resume = resume;
  } catch (const CLI::ParseError& e) {
    return gei::commandLineExitCode(app, e);
  }
  if (!run->parsed()) return plan_exit_code;
  const auto& stop = gei::runtime::installStopHandler();
  gei::runtime::resolveDefaults(node);
  auto log = gei::runtime::makeLogger("utility", node.out_dir.empty() ? "" : node.out_dir + "/logs/utility.log");
  return gei::runtime::runLogged(*log, [&]() -> int {
    auto scenario = gei::scenario::loadScenario(node.scenario_file);
    if (mpc_options.time_limit_s <= 0) mpc_options.time_limit_s = scenario.mpc.time_limit_s;
    if (mpc_options.rel_gap < 0) mpc_options.rel_gap = scenario.mpc.rel_gap;
    mpc_options.threads = scenario.mpc.threads;
    if (controller.empty())
      controller = scenario.controller == gei::scenario::ControllerKind::kMpc ? "mpc" : "greedy";
    // The utility forecasts its own PVs from the scenario day's irradiance (STC 1000 W/m2).
    auto profiles = gei::profiles::loadDayProfiles(scenario.profiles_dir);
    gei::controller::PvForecaster pv_forecast = [scenario, profiles](gei::SimSeconds t) {
      gei::controller::PvForecast out(scenario.pvs.size());
      for (size_t i = 0; i < scenario.pvs.size(); ++i)
        for (int j = 0; j < scenario.horizon; ++j) {
          const double ghi = profiles.ghiWm2(t + gei::SimSeconds{j} * scenario.dt_s);
          out[i].push_back(gei::scenario::pvAvailableKw(scenario.pvs[i], ghi));
        }
      return out;
    };
    gei::controller::Policy policy;
    std::unique_ptr<gei::mpc::MpcPolicy> mpc;
    if (controller == "mpc") {
      mpc_options.snapshot_dir = node.out_dir.empty() || !write_snapshots ? "" : node.out_dir + "/snapshots";
      mpc = std::make_unique<gei::mpc::MpcPolicy>(scenario, mpc_options, log);
      policy = [&mpc](const gei::state::GridSnapshot& g, const std::map<int, gei::state::FlexRange>& r,
                      const gei::controller::PvForecast& pv) { return mpc->plan(g, r, pv); };
    } else {
      policy = [&scenario](const gei::state::GridSnapshot& g, const std::map<int, gei::state::FlexRange>& r,
                           const gei::controller::PvForecast& pv) { return gei::greedy::planGreedy(scenario, g, r, pv); };
    }
    gei::controller::PolicyState state;
    if (mpc) {
      state.save = [&mpc](gei::io::CheckpointWriter& w) { mpc->saveCheckpoint(w); };
      state.restore = [&mpc](const gei::io::CheckpointReader& r) { mpc->restoreCheckpoint(r); };
    }
    gei::controller::ControllerApp app_(node, scenario, controller, policy, pv_forecast, log, state, faults);
    return app_.run(stop);
  });
}
