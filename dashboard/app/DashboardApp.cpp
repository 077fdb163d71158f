#include "dashboard/app/DashboardApp.h"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include "common/core/Error.h"
#include "common/core/ExitCode.h"
#include "common/feeder/DssParser.h"
#include "common/runtime/Node.h"
#include "common/scenario/ScenarioLoader.h"
#include "dashboard/app/LiveFeed.h"
#include "dashboard/core/DashboardModel.h"
#include "dashboard/core/FeederLayout.h"
#include "dashboard/core/RunReplay.h"
#include "dashboard/server/HttpServer.h"

namespace gei::dashboard {

namespace fs = std::filesystem;

DashboardApp::DashboardApp(DashboardOptions options, std::shared_ptr<spdlog::logger> log)
    : options_(std::move(options)), log_(std::move(log)) {}

namespace {
// The scenario file of a replay: the one given, else the run's own by name in data/scenarios.
std::string replayScenario(const DashboardOptions& o) {
  if (!o.scenario_file.empty()) return o.scenario_file;
  const std::string name = runScenarioName(o.replay_dir);
  if (name.empty())
    throw InputError("run folder '" + o.replay_dir +
                     "' has no summary.json naming its scenario; expected --scenario FILE (the run's scenario)");
  const fs::path file = fs::path(runtime::dataDir()) / "scenarios" / (name + ".yaml");
  if (!fs::is_regular_file(file))
    throw InputError("the run's scenario '" + name + "' is not " + file.string() +
                     "; expected --scenario FILE (the run's scenario, for the feeder's drawing)");
  return file.string();
}
}  // namespace

int DashboardApp::run(const std::atomic<bool>& stop) {
  const bool replay = !options_.replay_dir.empty();
  if (replay) {
    if (!fs::is_directory(options_.replay_dir))
      throw InputError("--replay: run folder '" + options_.replay_dir + "' does not exist");
    if (const auto missing = missingRunFiles(options_.replay_dir); !missing.empty()) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      throw InputError("--replay: run folder '" + options_.replay_dir + "' lacks " + list +
                       " (expected a folder written by grid_sim run --out, e.g. run_scenario.sh --out)");
    }
  } else if (options_.scenario_file.empty()) {
    throw InputError("--scenario FILE is required for a live dashboard (or --replay RUN_DIR for a finished run)");
  }
  const std::string scenario_file = replay ? replayScenario(options_) : options_.scenario_file;
  const auto scenario = scenario::loadScenario(scenario_file);
  const auto feeder = feeder::loadDss(scenario.feeder_file);
  DashboardModel model(feederLayout(scenario, feeder), replay ? Mode::kReplay : Mode::kLive);

  std::unique_ptr<LiveFeed> feed;
  if (replay) {
    auto run = loadRun(options_.replay_dir, scenario);
    log_->info("replay of {}: {} steps{}", options_.replay_dir, run.steps.size(), run.finished ? "" : " (run not finished)");
    model.setRun(std::move(run.steps), run.finished);
  }

  HttpServer server(model);
  const auto bound = server.bind(options_.port);
  if (!bound.ok) throw InputError(bound.error);
  if (!replay) {
    LiveOptions lo;
    lo.domain_id = options_.domain_id;
    lo.qos_file = options_.qos_file.empty() ? runtime::dataDir() + "/dds/gei_qos.xml" : options_.qos_file;
    lo.security_dir = options_.security_dir;
    feed = std::make_unique<LiveFeed>(lo, model);
  }
  std::thread http([&server] { server.serve(); });
  // The one line a launcher reads: where the page is.
  std::cout << "dashboard: http://127.0.0.1:" << bound.port << "/ ("
            << (replay ? "replay of " + options_.replay_dir : "live, DDS domain " + std::to_string(options_.domain_id))
            << ")" << std::endl;
  while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  log_->info("stopping");
  feed.reset();  // no more samples into the model
  server.stop();
  http.join();
  return kExitOk;
}

}  // namespace gei::dashboard
