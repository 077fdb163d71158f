#pragma once
// The grid_sim process: owns simulated time and runs the lockstep protocol of DESIGN.md
// (SimClock phases 2, 3, 4 with a StepDone barrier each), applies the utility's plan
// through the interlocks, computes what happens on the feeder, and records everything.
#include <spdlog/logger.h>

#include <atomic>
#include <memory>

#include "common/runtime/Node.h"
#include "common/scenario/Scenario.h"

namespace gei::gridsim {

// grid_sim run --resume (go on from OUT/grid_sim.state) and --crash-at K:PHASE.
struct GridSimFaults {
  bool resume = false;
  int crash_step = -1;  // kill -9 of itself once the clock of this step's phase is out
  int crash_phase = 0;  // 2 ranges, 3 plan, 4 operation
};

class GridSimApp {
 public:
  GridSimApp(const runtime::NodeOptions& options, scenario::Scenario scenario,
             std::shared_ptr<spdlog::logger> log, GridSimFaults faults = {});
  int run(const std::atomic<bool>& stop);

 private:
  runtime::NodeOptions options_;
  scenario::Scenario scenario_;
  std::shared_ptr<spdlog::logger> log_;
  GridSimFaults faults_;
};

}  // namespace gei::gridsim
