// Per-house solve time of the GEI house model: each step solves the upper bound, the
// lower bound and the tracking operation (dispatch = midpoint of the range, so all three
// problems run every step). 85 houses (the IEEE 123 load buses), 16 steps 09:00-12:45.
// Usage: bench_house [DATA_DIR] [N_HOUSES]   (see --help)
// Prints wall and CPU time per house per step (median, 95th percentile, max), the Ipopt
// iterations and the fallbacks. Figures only; nothing is asserted.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "common/core/CommandLine.h"
#include "common/core/Error.h"
#include "gei_agent/house/GeiHouse.h"

using namespace gei::house;

namespace {
double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}
double pct(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"GEI house model benchmark: CPU and wall time per house per step (range and operation)"};
  std::string data = "data";
  int max_houses = 1000;
  app.add_option("data_dir", data, "the data folder with weather/ and profiles/ (default: data)")
      ->check(CLI::ExistingDirectory);
  // Only the first N houses: quick comparisons of solver options.
  app.add_option("n_houses", max_houses, "only the first N of the 85 houses")->check(CLI::Range(1, 1000));
  if (int rc = 0; !gei::parseCommandLine(app, argc, argv, rc)) return rc;
  DayProfiles day;
  try {
    day = loadDayProfiles(data);
  } catch (const gei::InputError& e) {
    std::fprintf(stderr, "bench_house: %s\n", e.what());
    return gei::kExitBadInput;
  }
  const int buses[] = {1,  2,  4,  5,  6,  7,  9,  10, 11, 12, 16, 17,  19,  20,  22,  24,  28,  29, 30, 31, 32, 33,
                       34, 35, 37, 38, 39, 41, 42, 43, 45, 46, 47, 48,  49,  50,  51,  52,  53,  55, 56, 58, 59, 60,
                       62, 63, 64, 65, 66, 68, 69, 70, 71, 73, 74, 75,  76,  77,  79,  80,  82,  83, 84, 85, 86, 87,
                       88, 90, 92, 94, 95, 96, 98, 99, 100, 102, 103, 104, 106, 107, 109, 111, 112, 113, 114};
  std::vector<double> wall_ms, cpu_ms, range_cpu_ms, op_cpu_ms, iters;
  int range_fallbacks = 0, op_fallbacks = 0, n_houses = 0;
  for (int id : buses) {
    if (n_houses == max_houses) break;
    ++n_houses;
    GeiHouse house(drawHouseParams(1, id), day, 1);
    for (gei::SimSeconds t = 9 * 3600; t <= 12 * 3600 + 45 * 60; t += 900) {
      const auto w0 = std::chrono::steady_clock::now();
      const double c0 = cpuMs();
      const FlexRange r = house.estimateRange(t);
      const double c1 = cpuMs();
      std::vector<double> mid(r.lower_kw.size());
      for (std::size_t j = 0; j < mid.size(); ++j) mid[j] = 0.5 * (r.lower_kw[j] + r.upper_kw[j]);
      const MeterSample m = house.operate(t, true, &mid);
      const double c2 = cpuMs();
      wall_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count());
      cpu_ms.push_back(c2 - c0);
      range_cpu_ms.push_back(c1 - c0);
      op_cpu_ms.push_back(c2 - c1);
      iters.push_back(m.log.iterations);
      range_fallbacks += r.fallback() ? 1 : 0;
      op_fallbacks += m.source != OpSource::kSolved ? 1 : 0;
    }
  }
  std::printf("house bench: %d houses x 16 steps (09:00-12:45), 3 Ipopt problems per step (N=12)\n", n_houses);
  std::printf("  per house per step  wall ms: median %.1f  p95 %.1f  max %.1f\n", pct(wall_ms, 0.5),
              pct(wall_ms, 0.95), pct(wall_ms, 1.0));
  std::printf("  per house per step  CPU ms:  median %.1f  p95 %.1f  max %.1f\n", pct(cpu_ms, 0.5), pct(cpu_ms, 0.95),
              pct(cpu_ms, 1.0));
  std::printf("    range (upper+lower) CPU ms: median %.1f  p95 %.1f;  operation (track) CPU ms: median %.1f  p95 %.1f\n",
              pct(range_cpu_ms, 0.5), pct(range_cpu_ms, 0.95), pct(op_cpu_ms, 0.5), pct(op_cpu_ms, 0.95));
  std::printf("  Ipopt iterations per house per step: median %.0f  p95 %.0f\n", pct(iters, 0.5), pct(iters, 0.95));
  std::printf("  fallbacks: range %d, operation %d of %zu steps\n", range_fallbacks, op_fallbacks, wall_ms.size());
  return 0;
}
