#pragma once
// What grid_sim carries from one step to the next besides the topology and the physics:
// the run's running figures and memories, as a resumed grid_sim restores them from its
// checkpoint (GridSimCheckpoint.h).
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/core/SimTime.h"
#include "grid_sim/physics/FeederPhysics.h"

namespace gei::gridsim {

// The run's physics figures for summary.json, accumulated step by step.
struct PhysicsSummary {
  double max_rocof_hz_s = 0, min_frequency_hz = 60, max_qss_deviation_hz = 0;
  double v_min_pu = 0, v_max_pu = 0, max_nadir_diff_hz = 0, max_rocof_diff_hz_s = 0;
  bool any_voltage = false;
  physics::ViolationCounts violations;
  std::optional<SimSeconds> merged_at;
  std::vector<std::string> ac_failures;
  // Islands off the TG whose realized output left the plan's stated mismatch (StepMismatch.h).
  int mismatch_island_steps = 0, mismatch_beyond_stated = 0;
  double mismatch_largest_kw = 0, mismatch_largest_of_stated = 0;

  // One step's islands: realized less planned output summed over each island's GFMs
  // against the sum of their stated bounds (GFMs without a planned output are left out).
  void addMismatch(const physics::StepPhysics& r, const std::vector<double>& planned_dp_kw,
                   const std::vector<double>& stated_kw) {
    std::map<int, std::pair<double, double>> island;  // island -> (difference, bound)
    for (size_t i = 0; i < r.gfms.size() && i < planned_dp_kw.size() && i < stated_kw.size(); ++i) {
      const auto& g = r.gfms[i];
      if (g.tg_tied || g.island < 0 || !std::isfinite(planned_dp_kw[i]) || !std::isfinite(stated_kw[i])) continue;
      island[g.island].first += g.dp_kw - planned_dp_kw[i];
      island[g.island].second += stated_kw[i];
    }
    for (const auto& [isl, d] : island) {
      ++mismatch_island_steps;
      const double off = std::abs(d.first);
      if (off > d.second + 1e-9) ++mismatch_beyond_stated;
      mismatch_largest_kw = std::max(mismatch_largest_kw, off);
      if (d.second > 0) mismatch_largest_of_stated = std::max(mismatch_largest_of_stated, off / d.second);
    }
  }

  void add(int k, SimSeconds t, const physics::StepPhysics& r) {
    violations += r.violations;
    if (!r.ac_converged) ac_failures.push_back("step " + std::to_string(k) + ": " + r.ac_message);
    if (!r.voltages.empty()) {
      v_min_pu = any_voltage ? std::min(v_min_pu, r.v_min_pu) : r.v_min_pu;
      v_max_pu = any_voltage ? std::max(v_max_pu, r.v_max_pu) : r.v_max_pu;
      any_voltage = true;
    }
    for (size_t i = 0; i < r.gfms.size(); ++i) {
      const auto& g = r.gfms[i];
      max_rocof_hz_s = std::max(max_rocof_hz_s, std::abs(g.sim_rocof_hz_s));
      min_frequency_hz = std::min(min_frequency_hz, g.f_min_hz);
      max_qss_deviation_hz = std::max(max_qss_deviation_hz, std::abs(g.sim_qss_hz - 60.0));
      max_nadir_diff_hz = std::max(max_nadir_diff_hz, std::abs(g.sim_nadir_hz - g.pred_nadir_hz));
      max_rocof_diff_hz_s = std::max(max_rocof_diff_hz_s, std::abs(g.sim_rocof_hz_s - g.pred_rocof_hz_s));
      for (size_t j = 0; j < i && !merged_at; ++j)
        if (r.gfms[j].island == g.island) merged_at = t;
    }
  }
};

struct RunState {
  int completed_step = -1;  // the last step recorded
  std::uint64_t run_id = 0;
  double startup_s = 0;          // from waiting for the participants (after its own set-up)
  double startup_since_launch_s = 0;  // from this process's start (launchers start it first)
  std::set<int> absent;             // houses declared missing at a barrier deadline
  std::map<int, double> last_p_kw;  // each house's last reading, for the energy an absence cost
  std::map<std::string, std::string> last_hello;  // each participant's last "ready" note
  bool utility_alive = true;
  std::vector<double> f_shift, planned_p_kw, pv_cap_kw;
  std::vector<double> stated_mismatch_kw;  // the plan's bound on |realized - planned output| (NaN: none)
  nlohmann::json gfm_trips = nlohmann::json::array(), sync_closes_done = nlohmann::json::array();
  double net_served_kwh = 0;
  std::vector<double> plan_solve_s, plan_gap;
  int plan_repairs = 0, plan_fallbacks = 0;
  // Wall time of phases 2-4 (ranges, plan, operation), step by step.
  std::array<std::vector<double>, 5> phase_step_s{};
  void timed(int phase, double s) { phase_step_s[phase].push_back(s); }
  std::string policy;
  double physics_s = 0, steps_wall_s = 0;
  int foreign_seen = 0, second_utility_seen = 0;
  // GridEvents: what changed since the last step, and the running totals.
  std::vector<bool> switches_before;
  bool tg_before = false;
  std::set<int> absent_before;
  double restored_so_far_kwh = 0;
  int refused_so_far = 0;
  PhysicsSummary phys_sum;
};

}  // namespace gei::gridsim
