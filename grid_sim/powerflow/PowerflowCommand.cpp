#include "grid_sim/powerflow/PowerflowCommand.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>

#include "common/core/Error.h"
#include "common/core/ExitCode.h"
#include "common/feeder/DssParser.h"
#include "common/feeder/TapTable.h"
#include "grid_sim/powerflow/PowerFlowNetwork.h"

namespace gei::powerflow {
namespace {

struct Options {
  std::string feeder, taps, out;
};

int run(const Options& o) {
  try {
    feeder::FeederModel m = feeder::loadDss(o.feeder);
    if (!o.taps.empty()) feeder::applyTaps(m, feeder::readTapsCsv(o.taps), o.taps);
    PowerFlowNetwork net(std::move(m));
    PowerFlowResult r = net.solve();
    std::printf("power flow %s: %d iterations, largest mismatch %.3g kVA\n", toString(r.status), r.iterations,
                r.max_mismatch_kva);
    if (!r.converged()) {
      std::fprintf(stderr, "error: %s\n", r.message.c_str());
      return kExitRuntimeError;
    }
    std::ofstream out(o.out);
    if (!out) throw InputError(locate(o.out, 0, "cannot write the output file"));
    out << "bus,phase,v_pu,angle_deg\n";
    char buf[128];
    for (const auto& n : r.nodes) {
      std::snprintf(buf, sizeof buf, "%s,%d,%.6f,%.4f\n", n.bus.c_str(), n.phase, std::abs(n.v_pu),
                    std::arg(n.v_pu) * 180.0 / std::numbers::pi);
      out << buf;
    }
    if (!r.deenergized.empty()) std::printf("%zu de-energized nodes left out\n", r.deenergized.size());
    return kExitOk;
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void addPowerflowCommand(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("powerflow", "Solve the AC power flow of an OpenDSS feeder file");
  sub->add_option("--feeder", opts->feeder, "feeder file (.dss)")->required();
  sub->add_option("--taps", opts->taps, "fixed regulator taps, CSV transformer,tap_pu");
  sub->add_option("--out", opts->out, "node voltages, CSV bus,phase,v_pu,angle_deg")->required();
  sub->callback([opts, &exit_code] { exit_code = run(*opts); });
}

}  // namespace gei::powerflow
