#pragma once
// The black-start MPC as a controller policy: each step it turns the scenario, the grid
// state and the houses' ranges into a BlackStartInput, solves it (gei_milp, CBC,
// warm-started from the previous plan), and returns the plan's first step. Snapshots of
// every step's input can be written for the offline `plan` command.
#include <spdlog/logger.h>

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "common/io/Checkpoint.h"
#include "common/scenario/Scenario.h"
#include "common/state/GridSnapshot.h"
#include "utility_controller/milp/BlackStartInput.h"
#include "utility_controller/milp/BlackStartPlan.h"
#include "utility_controller/mpc/PlanVerifier.h"

namespace gei::mpc {

struct MpcOptions {
  double time_limit_s = 45.0;
  double rel_gap = 0.005;
  int threads = 2;
  std::string snapshot_dir;  // empty: no snapshots
};

// What the solver did at one step, for the controller's log and the run summary.
struct MpcStepStats {
  int step = 0;
  double solve_s = 0;
  double gap = 0;
  std::string status;
  bool fallback = false;
  int rows = 0, columns = 0, binaries = 0;
  int repairs = 0;  // re-solves after the first interval failed the frequency check
};

// What the utility plans for a house that grid_sim serves but that sent no valid range this
// step: the previous plan's dispatch for it, realigned to the step at t0_s, as a degenerate
// range [p, p] over n intervals. None when the previous plan has no dispatch for the house.
std::optional<state::FlexRange> heldRange(const milp::BlackStartPlan& previous, const std::string& house_id,
                                          SimSeconds t0_s, int n);

class MpcPolicy {
 public:
  MpcPolicy(const scenario::Scenario& s, MpcOptions options, std::shared_ptr<spdlog::logger> log);
  state::PlanDecision plan(const state::GridSnapshot& grid, const std::map<int, state::FlexRange>& ranges,
                           const std::vector<std::vector<double>>& pv_forecast_kw);
  // The MILP input for a step (also what a snapshot holds).
  milp::BlackStartInput buildInput(const state::GridSnapshot& grid, const std::map<int, state::FlexRange>& ranges,
                                   const std::vector<std::vector<double>>& pv_forecast_kw) const;
  const std::vector<MpcStepStats>& stats() const { return stats_; }
  // The full-horizon previous plan (its warm start and the shift grid_sim keeps), so that a
  // restarted utility plans as the one before it would have.
  void saveCheckpoint(io::CheckpointWriter& w) const;
  void restoreCheckpoint(const io::CheckpointReader& r);

 private:
  static constexpr int kMaxRepairs = 6;
  static constexpr double kMinRepairS = 2.0;  // no repair started with less time left
  const scenario::Scenario& s_;
  MpcOptions options_;
  std::shared_ptr<spdlog::logger> log_;
  milp::Network network_;             // the feeder, built once
  std::vector<int> switch_of_scenario_;  // scenario switch index -> network switch index
  std::vector<int> block_of_scenario_;   // scenario block index -> network block index
  VerifyLimits verify_limits_;           // the scenario's frequency limits, for the plan check
  int tg_bus_ = -1;                      // network bus index of the feeder's source (the TG)
  std::vector<double> gamma_;            // nadir factor of each GFM (its VSG model)
  std::optional<milp::BlackStartPlan> previous_;
  std::vector<MpcStepStats> stats_;
};

}  // namespace gei::mpc
