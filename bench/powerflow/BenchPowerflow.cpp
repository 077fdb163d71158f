// Power-flow timings on the IEEE 123 feeder (Kersting's taps): median of 200
// solves with the factorization reused, of 200 solves after a tap change
// (numeric refactorization), and of 200 after a switch change (new topology,
// symbolic analysis + factorization). Run from the repository root.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "common/core/CommandLine.h"
#include "common/feeder/DssParser.h"
#include "common/feeder/TapTable.h"
#include "grid_sim/powerflow/PowerFlowNetwork.h"

using namespace gei;

namespace {
template <class F>
double medianMs(int n, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) {
    auto a = std::chrono::steady_clock::now();
    f(i);
    auto b = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::milli>(b - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"power-flow benchmark on the IEEE 123 feeder: median solve times (run from the repository root)"};
  if (int rc = 0; !gei::parseCommandLine(app, argc, argv, rc)) return rc;
  feeder::FeederModel m = feeder::loadDss("data/ieee123/ieee123.dss");
  feeder::applyTaps(m, feeder::readTapsCsv("data/ieee123/kersting_taps.csv"), "kersting_taps.csv");
  powerflow::PowerFlowNetwork net(m);
  auto first = net.solve();
  if (!first.converged()) {
    std::fprintf(stderr, "power flow did not converge: %s\n", first.message.c_str());
    return 1;
  }
  int iters = 0;
  double reuse = medianMs(200, [&](int) { iters = net.solve().iterations; });
  double retap = medianMs(200, [&](int i) {
    net.setTap("reg4a", i % 2 ? 1.05 : 1.04375);
    net.solve();
  });
  double reswitch = medianMs(200, [&](int i) {
    net.setSwitch("sw3", i % 2 == 1);
    net.solve();
  });
  std::printf("IEEE 123 (%zu energized nodes, %d iterations per solve)\n", first.nodes.size(), iters);
  std::printf("  solve, factorization reused:   median %.3f ms over 200\n", reuse);
  std::printf("  solve after a tap change:      median %.3f ms over 200 (numeric refactorization)\n", retap);
  std::printf("  solve after a switch change:   median %.3f ms over 200 (new topology: analysis + factorization)\n",
              reswitch);
  std::printf("  symbolic analyses %d, numeric factorizations %d\n", net.symbolicAnalyses(), net.numericFactorizations());
  return 0;
}
