// grid_sim: simulated time, the feeder and the recorder.
//   grid_sim run --scenario S --out DIR [--domain D]
//   grid_sim houses --scenario S          (house ids, one per line, for the launcher)
//   grid_sim powerflow --feeder F.dss [--taps T.csv] --out V.csv
#include <CLI/CLI.hpp>

#include <iostream>

#include "common/core/Error.h"
#include "common/core/CommandLine.h"
#include "common/core/ExitCode.h"
#include "common/runtime/CrashAt.h"
#include "common/runtime/Node.h"
#include "common/scenario/ScenarioLoader.h"
#include "grid_sim/app/GridSimApp.h"
#include "grid_sim/powerflow/PowerflowCommand.h"

int main(int argc, char** argv) {
  CLI::App app{"grid_sim: owns simulated time, applies switching, computes the feeder, records"};
  app.require_subcommand(1);
  gei::runtime::NodeOptions node;
  auto* run = app.add_subcommand("run", "run the lockstep co-simulation");
  gei::runtime::addNodeOptions(*run, node);
  gei::gridsim::GridSimFaults faults;
  std::string crash_at;
  run->add_flag("--resume", faults.resume, "go on from OUT/grid_sim.state after its last recorded step");
  run->add_option("--crash-at", crash_at, "K:ranges, K:plan or K:operation: kill -9 itself once that clock is out");
  std::string houses_scenario;
  bool with_gei = false;
  auto* houses = app.add_subcommand("houses", "print the scenario's house ids, one per line");
  houses->add_option("--scenario", houses_scenario, "scenario YAML file")->required();
  houses->add_flag("--gei", with_gei, "print 'id gei|passive' per line");
  int powerflow_exit_code = gei::kExitOk;
  gei::powerflow::addPowerflowCommand(app, powerflow_exit_code);
  try {
    app.parse(argc, argv);
    if (!crash_at.empty()) {
      const auto c = gei::runtime::parseCrashAt(crash_at, {{"ranges", 2}, {"plan", 3}, {"operation", 4}});
      faults.crash_step = c.step;
      faults.crash_phase = c.phase;
    }
  } catch (const CLI::ParseError& e) {
    return gei::commandLineExitCode(app, e);
  }
  if (!run->parsed() && !houses->parsed()) return powerflow_exit_code;
  if (houses->parsed()) {
    try {
      const auto s = gei::scenario::loadScenario(houses_scenario);
      for (const auto& h : s.houses) {
        std::cout << h.id;
        if (with_gei) std::cout << (gei::scenario::hasGei(s, h.id) ? " gei" : " passive");
        std::cout << "\n";
      }
      return gei::kExitOk;
    } catch (const gei::InputError& e) {
      std::cerr << "grid_sim houses: " << e.what() << "\n";
      return gei::kExitBadInput;
    }
  }
  const auto& stop = gei::runtime::installStopHandler();
  gei::runtime::resolveDefaults(node);
  auto log = gei::runtime::makeLogger("grid_sim", node.out_dir.empty() ? "" : node.out_dir + "/logs/grid_sim.log");
  return gei::runtime::runLogged(*log, [&]() -> int {
    auto scenario = gei::scenario::loadScenario(node.scenario_file);
    gei::gridsim::GridSimApp sim(node, std::move(scenario), log, faults);
    return sim.run(stop);
  });
}
