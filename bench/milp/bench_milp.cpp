// Benchmark of the black-start MILP on a synthetic IEEE-123-sized instance at
// 100 % and 15 % GEI: model size, per-step solve time (median, max), gap, and
// the restoration sequence of the receding horizon. Prints figures; asserts nothing.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/milp/SyntheticFeeder.h"
#include "common/core/CommandLine.h"
#include "common/core/SimTime.h"
#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/BlackStartPlanner.h"

using namespace gei::milp;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void run(double gei, int steps, double time_limit_s, bool warm, unsigned seed) {
  const gei::SimSeconds t0 = 9 * 3600, tg_back = 11 * 3600 + 45 * 60;
  BlackStartInput in = bench::syntheticFeeder(gei, seed, t0, tg_back);
  in.options.time_limit_s = time_limit_s;
  const auto model = buildBlackStartModel(in);
  std::printf("\n== %.0f %% GEI: %zu rows, %zu columns, %d integers (%zu lines, %zu houses)\n", gei * 100.0,
              model.milp.rows.size(), model.milp.columns.size(), model.milp.numIntegers(), in.network.lines.size(),
              in.houses.size());
  std::vector<double> times, gaps;
  std::vector<std::string> energized_at(in.network.blocks.size(), "-");
  std::vector<std::string> closed_at(in.network.switches.size(), "-");
  double served_before_tg_kwh = 0.0;
  BlackStartPlan previous;
  bool have_previous = false;
  for (int step = 0; step < steps; ++step) {
    const StepResult r = planStep(in, warm && have_previous ? &previous : nullptr);
    if (r.log.size() > 1) std::printf("        %s\n", r.log[1].c_str());
    times.push_back(r.outcome.time_s);
    gaps.push_back(r.outcome.gap);
    std::printf("step %2d %s  %-11s %6.2f s  gap %6.3f %%  nodes %6ld  obj %9.2f%s%s\n", step,
                gei::formatClock(in.horizon.t0_s).c_str(), toString(r.outcome.status), r.outcome.time_s,
                100.0 * r.outcome.gap, r.outcome.nodes, r.outcome.objective,
                r.outcome.resolved_without_preprocessing ? "  (re-solved w/o preprocessing)" : "",
                r.plan.source == PlanSource::Fallback ? "  FALLBACK" : "");
    for (std::size_t b = 0; b < in.network.blocks.size(); ++b)
      if (r.plan.block_energized[b][0] && energized_at[b] == "-") energized_at[b] = gei::formatClock(in.horizon.t0_s);
    for (std::size_t s = 0; s < in.network.switches.size(); ++s)
      if (r.plan.switch_closed[s][0] && closed_at[s] == "-") closed_at[s] = gei::formatClock(in.horizon.t0_s);
    if (in.horizon.t0_s < tg_back)
      for (const auto& h : r.plan.houses) served_before_tg_kwh += std::max(0.0, h.dispatch_kw[0]) * 0.25;
    previous = r.plan;
    have_previous = true;
    in = bench::advance(in, r.plan, tg_back);
  }
  std::printf("solve time per step: median %.2f s, max %.2f s; gap: first %.3f %%, max %.3f %%\n", median(times),
              *std::max_element(times.begin(), times.end()), 100.0 * gaps.front(),
              100.0 * *std::max_element(gaps.begin(), gaps.end()));
  std::printf("served house energy before the TG returns (plan's first steps): %.1f kWh\n", served_before_tg_kwh);
  std::printf("blocks energized at:");
  for (std::size_t b = 0; b < in.network.blocks.size(); ++b)
    std::printf(" %s=%s", in.network.blocks[b].name.c_str(), energized_at[b].c_str());
  std::printf("\nswitches closed at:");
  for (std::size_t s = 0; s < in.network.switches.size(); ++s)
    std::printf(" %s=%s", in.network.switches[s].name.c_str(), closed_at[s].c_str());
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress visible when redirected
  CLI::App app("black-start MILP benchmark (synthetic IEEE-123-sized instance)");
  int steps = 16;
  double time_limit_s = 45.0;
  bool cold = false;
  unsigned seed = 7;
  std::vector<double> penetrations = {1.0, 0.15};
  app.add_option("--steps", steps, "receding-horizon steps from 09:00");
  app.add_option("--time-limit", time_limit_s, "CBC seconds per step");
  app.add_flag("--cold", cold, "no MIP start from the previous plan");
  app.add_option("--seed", seed, "instance seed");
  app.add_option("--gei", penetrations, "GEI fractions to run");
  if (int rc = 0; !gei::parseCommandLine(app, argc, argv, rc)) return rc;
  for (double g : penetrations) run(g, steps, time_limit_s, !cold, seed);
  return 0;
}
