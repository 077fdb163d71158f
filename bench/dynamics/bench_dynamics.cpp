// Cost of the frequency simulation per 15-minute interval, and its accuracy against the
// closed form, at the step sizes grid_sim may use. Prints figures; asserts nothing.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/core/CommandLine.h"
#include "common/dynamics/IslandSimulator.h"
#include "common/dynamics/VsgStepResponse.h"

using namespace gei::dynamics;

int main(int argc, char** argv) {
  CLI::App app{"frequency-simulation benchmark: cost per 15-minute interval and error against the closed form"};
  if (int rc = 0; !gei::parseCommandLine(app, argc, argv, rc)) return rc;
  std::printf("%-6s %-8s %12s %14s %14s\n", "gfms", "dt_s", "ms/interval", "nadir_err_Hz",
              "rocof_err_Hz/s");
  for (int n_gfm : {1, 2}) {
    std::vector<GfmUnit> gfms;
    for (int i = 0; i < n_gfm; ++i) gfms.push_back(GfmUnit{"BESS" + std::to_string(i + 1), {}});
    for (double dt : {0.01, 0.005, 0.001}) {
      IslandSimOptions o;
      o.dt_s = dt;
      const double p0 = 4.0 * n_gfm, p1 = 10.0 * n_gfm;
      const auto s0 = steadyState(gfms, p0, o);
      const int reps = dt < 0.002 ? 3 : 10;
      IslandSimResult r;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < reps; ++k) r = simulateIsland(gfms, s0, {{0.0, p1}}, o);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
          reps;
      VsgParams eq = gfms[0].params;
      eq.s_rated_kva *= n_gfm;
      const VsgStepResponse a(eq, p1 - p0);
      std::printf("%-6d %-8.3f %12.2f %14.2e %14.2e\n", n_gfm, dt, ms,
                  std::abs(r.f_min_hz - r.f_start_hz - a.nadirDeviationHz()),
                  std::abs(r.rocof_max_hz_s - a.rocofHzPerS(0.0)));
    }
  }
  return 0;
}
