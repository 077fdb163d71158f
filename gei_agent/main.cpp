// gei_agent: one house of the co-simulation.
//   gei_agent run --scenario S --house ID [--domain D] [--out DIR] [--resume]
//                 [--absent-steps K-M] [--crash-at K:ranges|plan|operation]
//   gei_agent flex --house FILE --at HH:MM --out R.json   (one step offline)
//   gei_agent spawn --exits FILE   (starts houses by fork on request: common/runtime/Spawner.h)
#include <CLI/CLI.hpp>

#include <malloc.h>
#include <sys/stat.h>
#include <unistd.h>

#include <iostream>

#include "common/core/Error.h"
#include "common/core/CommandLine.h"
#include "common/core/ExitCode.h"
#include "common/runtime/CrashAt.h"
#include "common/runtime/Node.h"
#include "common/runtime/Spawner.h"
#include "common/scenario/ScenarioLoader.h"
#include "gei_agent/agent/AgentApp.h"
#include "gei_agent/agent/GeiHouseAgent.h"
#include "gei_agent/agent/PassiveHouse.h"
#include "common/profiles/DayProfiles.h"
#include "gei_agent/house/FlexCommand.h"
#include "gei_agent/house/HouseParams.h"

int houseMain(int argc, const char* const* argv) {
  CLI::App app{"gei_agent: a house with or without Grid Edge Intelligence"};
  app.require_subcommand(1);
  std::string exits_file;
  auto* spawn = app.add_subcommand(
      "spawn", "start houses by fork, one per request line on stdin (NETNS, OUTPUT, NAME=VALUE..., --, "
               "run ARGS... separated by tabs); answers each with the child's PID");
  spawn->add_option("--exits", exits_file, "file each ended child is appended to as 'PID EXIT_CODE'")->required();
  gei::runtime::NodeOptions node;
  int house_id = -1;
  auto* run = app.add_subcommand("run", "run one house in the lockstep co-simulation");
  int flex_exit_code = gei::kExitOk;
  gei::house::addFlexCommand(app, flex_exit_code);
  gei::runtime::addNodeOptions(*run, node);
  run->add_option("--house", house_id, "house id (scenario houses[].id)")->required();
  gei::agent::AgentFaults faults;
  std::string absent_steps, crash_at;
  run->add_flag("--resume", faults.resume,
                "a restart: go on from the house's checkpoint (OUT/houses/house_ID.state); say so if there is none");
  run->add_option("--absent-steps", absent_steps,
                  "K-M: a reference absence; the house is silent for steps K..M (0-based) and back after");
  run->add_option("--crash-at", crash_at,
                  "K:ranges, K:plan or K:operation: kill -9 itself at step K before its range, once its range is sent "
                  "(so that it is away while the plan is made), or before its operation");
  try {
    app.parse(argc, argv);
    if (!absent_steps.empty()) {
      const auto dash = absent_steps.find('-');
      size_t a = 0, b = 0;
      try {
        faults.absent_from = std::stoi(absent_steps.substr(0, dash), &a);
        faults.absent_to = dash == std::string::npos ? -1 : std::stoi(absent_steps.substr(dash + 1), &b);
      } catch (const std::exception&) {
        faults.absent_to = -1;
      }
      if (dash == std::string::npos || a != dash || b != absent_steps.size() - dash - 1 || faults.absent_from < 0 ||
          faults.absent_to < faults.absent_from)
        throw CLI::ValidationError("--absent-steps", "'" + absent_steps + "': expected K-M with 0 <= K <= M");
    }
    if (!crash_at.empty()) {
      const auto c = gei::runtime::parseCrashAt(crash_at, {{"ranges", 2}, {"plan", 3}, {"operation", 4}});
      faults.crash_step = c.step;
      faults.crash_phase = c.phase;
    }
  } catch (const CLI::ParseError& e) {
    return gei::commandLineExitCode(app, e);
  }
  if (spawn->parsed()) {
    return gei::runtime::serveSpawns(STDIN_FILENO, STDOUT_FILENO, exits_file, [](const std::vector<std::string>& args) {
      std::vector<const char*> child_argv{"gei_agent"};
      for (const auto& a : args) child_argv.push_back(a.c_str());
      return houseMain(static_cast<int>(child_argv.size()), child_argv.data());
    });
  }
  if (!run->parsed()) return flex_exit_code;
  // What a house writes (its log, its private log) is its owner's only: files 0600,
  // folders 0700. Other users of the machine stay out; houses of one run share a user.
  ::umask(077);
  const auto& stop = gei::runtime::installStopHandler();
  gei::runtime::resolveDefaults(node);
  const std::string name = "house_" + std::to_string(house_id);
  auto log = gei::runtime::makeLogger(name, node.out_dir.empty() ? "" : node.out_dir + "/logs/" + name + ".log");
  return gei::runtime::runLogged(*log, [&]() -> int {
    auto scenario = gei::scenario::loadScenario(node.scenario_file);
    if (scenario.house(house_id) == nullptr) {
      throw gei::InputError(node.scenario_file + ": --house " + std::to_string(house_id) +
                            ": no such house in scenario.houses");
    }
    auto params = gei::house::drawHouseParams(scenario.seed, house_id);
    gei::house::validateHouseParams(params, name);
    auto profiles = gei::profiles::loadDayProfiles(scenario.profiles_dir);
    std::unique_ptr<gei::agent::HouseBehaviour> house;
    const bool gei = gei::scenario::hasGei(scenario, house_id);
    if (gei) {
      gei::house::GeiHouseConfig cfg;
      cfg.horizon = scenario.horizon;
      cfg.dt_s = scenario.dt_s;
      house = std::make_unique<gei::agent::GeiHouseAgent>(
          gei::house::GeiHouse(params, profiles, scenario.seed, cfg));
    } else {
      house = std::make_unique<gei::agent::PassiveHouse>(params, profiles, scenario.seed);
    }
    log->info("house {} on bus {} ({}), scenario {}", house_id, scenario.house(house_id)->bus,
              gei ? "GEI" : "passive", scenario.name);
    if (faults.absent_to >= scenario.steps())
      throw gei::InputError("--absent-steps " + absent_steps + ": the scenario has steps 0.." + std::to_string(scenario.steps() - 1));
    gei::agent::AgentApp agent(node, std::move(scenario), house_id, std::move(house), log, faults);
    return agent.run(stop);
  });
}

int main(int argc, char** argv) {
  // One malloc arena for all of a house's threads (glibc gives each thread its own, up to
  // 8 per core): a house allocates little and its threads rarely at once, and at 340
  // houses this keeps ~90 MiB of PSS (bench_scale.sh) with no phase slower. Set before
  // any thread starts; houses forked by `spawn` inherit it.
  mallopt(M_ARENA_MAX, 1);
  return houseMain(argc, argv);
}
