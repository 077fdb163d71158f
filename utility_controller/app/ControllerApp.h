#pragma once
// The utility_controller process: at phase 3 of every step it gathers the houses'
// flexibility ranges (validated; invalid ones rejected and logged), asks its policy for
// a plan, and publishes the ControlPlan, one DispatchSignal per house and, for grid_sim's
// recorder, their copy in DispatchLog chunks.
#include <spdlog/logger.h>

#include <atomic>
#include <functional>
#include <map>
#include <memory>

#include "common/io/Checkpoint.h"
#include "common/runtime/Node.h"
#include "common/scenario/Scenario.h"
#include "common/state/GridSnapshot.h"

namespace gei::controller {

using PvForecast = std::vector<std::vector<double>>;  // [pv][interval] kW
using Policy = std::function<state::PlanDecision(const state::GridSnapshot&,
                                                 const std::map<int, state::FlexRange>&,
                                                 const PvForecast&)>;
// The utility's own forecast of its PVs for intervals 1..N from time t.
using PvForecaster = std::function<PvForecast(SimSeconds t)>;

// What a policy carries from one step to the next, for the utility's checkpoint (the
// greedy baseline carries nothing).
struct PolicyState {
  std::function<void(io::CheckpointWriter&)> save = [](io::CheckpointWriter&) {};
  std::function<void(const io::CheckpointReader&)> restore = [](const io::CheckpointReader&) {};
};

// kill -9 of itself at step crash_step (fault injection; -1: never): on that step's clock
// of crash_phase, 2 (ranges) or 4 (operation), or before planning it (3).
struct ControllerFaults {
  int crash_step = -1;
  int crash_phase = 3;
  // A restart (--resume): join once the dead process's participant lease has run out.
  bool resume = false;
};

class ControllerApp {
 public:
  ControllerApp(const runtime::NodeOptions& options, scenario::Scenario scenario, std::string policy_name,
                Policy policy, PvForecaster pv_forecast, std::shared_ptr<spdlog::logger> log,
                PolicyState policy_state = {}, ControllerFaults faults = {});
  int run(const std::atomic<bool>& stop);

 private:
  [[noreturn]] void crash(int step, const char* when) const;

  runtime::NodeOptions options_;
  scenario::Scenario scenario_;
  std::string policy_name_;
  Policy policy_;
  PvForecaster pv_forecast_;
  std::shared_ptr<spdlog::logger> log_;
  PolicyState policy_state_;
  ControllerFaults faults_;
};

// Empty when the range is usable: the horizon's length, finite values, lower <= upper
// (within 1e-6 kW), and a known house. Else why not.
std::string checkRange(const scenario::Scenario& s, int house_id, const std::vector<double>& lower,
                       const std::vector<double>& upper);

}  // namespace gei::controller
