#pragma once
// The dashboard process: live (a read-only DDS participant beside a running scenario) or
// replay (a finished run's folder), and in both the web server on 127.0.0.1.
#include <spdlog/logger.h>

#include <atomic>
#include <memory>
#include <string>

namespace gei::dashboard {

struct DashboardOptions {
  std::string scenario_file;  // live: required; replay: default data/scenarios/<run's scenario>.yaml
  std::string replay_dir;     // empty: live
  int domain_id = 0;
  std::string qos_file;       // default <data>/dds/gei_qos.xml
  std::string security_dir;   // empty: GEI_SECURITY_DIR, if set
  int port = 8050;
};

class DashboardApp {
 public:
  DashboardApp(DashboardOptions options, std::shared_ptr<spdlog::logger> log);
  // Serves until `stop`. Throws InputError for bad input (missing files, a port in use).
  int run(const std::atomic<bool>& stop);

 private:
  DashboardOptions options_;
  std::shared_ptr<spdlog::logger> log_;
};

}  // namespace gei::dashboard
