#pragma once
// What every process shares: the stop flag set by SIGINT/SIGTERM, the logger, the
// common command-line options and where the project's data lives.
#include <spdlog/logger.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace gei::runtime {

// Installs SIGINT/SIGTERM handlers that only set an atomic flag (async-signal-safe).
const std::atomic<bool>& installStopHandler();

// A logger writing to stderr and, when log_file is not empty, to that file.
std::shared_ptr<spdlog::logger> makeLogger(const std::string& name, const std::string& log_file);

// The repository's data/ directory (compiled in; GEI_DATA_DIR overrides it).
std::string dataDir();

struct NodeOptions {
  std::string scenario_file;
  int domain_id = 0;
  std::string qos_file;  // default: <data>/dds/gei_qos.xml
  std::string out_dir;   // where logs and results go; empty = no files
};

// Runs a process body and turns its exceptions into exit codes: bad input (InputError)
// -> 2, anything else -> 1, each logged with its message.
int runLogged(spdlog::logger& log, const std::function<int()>& body);

// Ends a process whose run has finished (its files written) without deleting its DDS
// participants, so that they do not announce their leaving. Fast DDS 2.9 (Debian's build
// keeps its assertions) aborts a process now and then when many of its remote participants
// announce their leaving at once: a remote participant's lease timer can fire on the proxy
// that the announcement has just released (PDP::check_remote_participant_liveliness
// asserts on its GUID), 1 run in about 25 at 340 houses. A participant that leaves silently
// is dropped by lease on the event thread, which does not race with itself. Flushes the
// log and the standard streams, then _Exit(code): no destructor runs.
[[noreturn]] void exitFinishedRun(spdlog::logger& log, int code);

// Adds --scenario, --domain, --qos and --out to a (sub)command.
void addNodeOptions(CLI::App& app, NodeOptions& options);
// Fills defaults after parsing.
void resolveDefaults(NodeOptions& options);

}  // namespace gei::runtime
