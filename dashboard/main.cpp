// dashboard: the live page of a run, or the replay of a finished one.
//   dashboard --scenario S [--domain D] [--port P]      live, beside run_scenario.sh
//   dashboard --replay RUN_DIR [--scenario S] [--port P]
#include <CLI/CLI.hpp>

#include <iostream>

#include "common/core/ExitCode.h"
#include "common/runtime/Node.h"
#include "dashboard/app/DashboardApp.h"

int main(int argc, char** argv) {
  CLI::App app{"dashboard: a read-only web page of a black-start run on http://127.0.0.1:PORT/ (live over DDS, or "
               "the replay of a run folder)"};
  gei::dashboard::DashboardOptions o;
  app.add_option("--scenario", o.scenario_file, "scenario YAML file (the feeder's drawing; required live)")
      ->check(CLI::ExistingFile);
  app.add_option("--replay", o.replay_dir, "serve this finished run folder (its CSVs) instead of a live run");
  app.add_option("--domain", o.domain_id, "DDS domain id of the run (live)")->check(CLI::Range(0, 232));
  app.add_option("--qos", o.qos_file, "DDS QoS profile file (default data/dds/gei_qos.xml)")->check(CLI::ExistingFile);
  app.add_option("--security-dir", o.security_dir,
                 "DDS Security files of make_security.sh (the observer identity is used; default GEI_SECURITY_DIR)");
  app.add_option("--port", o.port, "TCP port on 127.0.0.1 (0: any free one, printed)")->check(CLI::Range(0, 65535));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    if (rc == 0) return gei::kExitOk;
    std::cerr << "expected: dashboard --scenario FILE [--domain D] [--port P] (live), or dashboard --replay RUN_DIR "
                 "[--scenario FILE] [--port P]\n";
    return gei::kExitBadInput;
  }
  const auto& stop = gei::runtime::installStopHandler();
  auto log = gei::runtime::makeLogger("dashboard", "");
  return gei::runtime::runLogged(*log, [&] {
    gei::dashboard::DashboardApp dashboard(o, log);
    return dashboard.run(stop);
  });
}
