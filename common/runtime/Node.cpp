#include "common/runtime/Node.h"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "common/core/Error.h"
#include "common/core/ExitCode.h"

namespace gei::runtime {

namespace {
std::atomic<bool> g_stop{false};  // the one process-wide flag a signal handler may touch
extern "C" void onSignal(int) { g_stop.store(true); }
}  // namespace

const std::atomic<bool>& installStopHandler() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  return g_stop;
}

std::shared_ptr<spdlog::logger> makeLogger(const std::string& name, const std::string& log_file) {
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::stderr_sink_mt>());
  if (!log_file.empty()) {
    std::filesystem::create_directories(std::filesystem::path(log_file).parent_path());
    // Appended, not truncated: a restarted process keeps what the one before it logged.
    sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file, false));
  }
  auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  logger->flush_on(spdlog::level::info);
  return logger;
}

void exitFinishedRun(spdlog::logger& log, int code) {
  log.info("leaving without deleting the DDS participants (see common/runtime/Node.h)");
  log.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}

std::string dataDir() {
  if (const char* env = std::getenv("GEI_DATA_DIR")) return env;
  return GEI_DEFAULT_DATA_DIR;
}

int runLogged(spdlog::logger& log, const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    log.error("{}", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    log.error("{}", e.what());
    return kExitRuntimeError;
  }
}

void addNodeOptions(CLI::App& app, NodeOptions& o) {
  app.add_option("--scenario", o.scenario_file, "scenario YAML file")->required();
  app.add_option("--domain", o.domain_id, "DDS domain id (0-232)")->check(CLI::Range(0, 232));
  app.add_option("--qos", o.qos_file, "Fast DDS XML QoS profiles (default: data/dds/gei_qos.xml)");
  app.add_option("--out", o.out_dir, "run folder for logs and results");
}

void resolveDefaults(NodeOptions& o) {
  if (o.qos_file.empty()) o.qos_file = dataDir() + "/dds/gei_qos.xml";
}

}  // namespace gei::runtime
