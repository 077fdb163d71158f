#pragma once
// The scenario: everything a run needs that is not private to a house. Parsed from
// YAML into typed structs; keys, defaults and bounds live in ScenarioKeys.h only.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "common/core/SimTime.h"
#include "common/scenario/ScenarioKeys.h"

namespace gei::scenario {

enum class SwitchType { kEsw, kSsw };
enum class ControllerKind { kGreedy, kMpc };

struct SwitchSpec {
  std::string name;
  std::string from_bus;
  std::string to_bus;
  SwitchType type = SwitchType::kEsw;
  int block_a = -1;  // index into Scenario::blocks of from_bus's block (derived)
  int block_b = -1;  // ... and of to_bus's block
};

struct BlockSpec {
  std::string name;
  std::vector<std::string> buses;
};

struct GfmSpec {
  std::string name;
  std::string bus;
  int block = -1;  // derived
  double s_rated_kva = 0;
  double e_max_kwh = 0;
  double soc_initial = 0;
  double soc_min = 0;
  double inertia_h_s = 0;
  double damping_pu = 0;
  double droop_pu = 0;
  double governor_tau_s = 0;
  double v_ref_pu = keyDefault("gfms[]", "v_ref_pu");
};

struct PvSpec {
  std::string name;
  std::string bus;
  int block = -1;  // derived
  double p_rated_kw = 0;
};

// Available power of a grid-following PV: rated power scaled by GHI / 1000 W/m2 (STC),
// capped at rated. The utility forecasts with it and grid_sim simulates with it.
inline double pvAvailableKw(const PvSpec& pv, double ghi_w_m2) {
  return std::clamp(ghi_w_m2 / 1000.0, 0.0, 1.0) * pv.p_rated_kw;
}

struct HouseSpec {
  int id = 0;
  std::string bus;
  std::vector<int> phases;  // 1, 2, 3
  int block = -1;           // derived
};

struct TgSpec {
  std::string bus;
  int block = -1;  // derived
  double s_rated_kva = 0;
  SimSeconds returns_at_s = 0;
};

struct Limits {
  double frequency_min_hz = keyDefault("limits", "frequency_min_hz");
  double frequency_max_hz = keyDefault("limits", "frequency_max_hz");
  double qss_max_deviation_hz = keyDefault("limits", "qss_max_deviation_hz");
  double nadir_max_deviation_hz = keyDefault("limits", "nadir_max_deviation_hz");
  double rocof_hz_per_s = keyDefault("limits", "rocof_hz_per_s");
  double voltage_min_pu = keyDefault("limits", "voltage_min_pu");
  double voltage_max_pu = keyDefault("limits", "voltage_max_pu");
};

struct SynchronismLimits {
  double frequency_hz = keyDefault("synchronism", "frequency_hz");
  double voltage_pct = keyDefault("synchronism", "voltage_pct");
  double angle_deg = keyDefault("synchronism", "angle_deg");
};

// The black-start MPC's solver settings (utility_controller --mpc-* options override).
struct MpcSpec {
  double time_limit_s = keyDefault("mpc", "time_limit_s");  // per step; the incumbent is kept when it is reached
  double rel_gap = keyDefault("mpc", "rel_gap");
  int threads = static_cast<int>(keyDefault("mpc", "threads"));
  // Constraint tightening against what the MPC's model does not see (lossless
  // LinDist3Flow, forecast and tracking errors): the plan keeps RoCoF, nadir, QSS
  // deviation and the frequency band within (1 - frequency_margin) of their limits and
  // each GFM's apparent power within (1 - capacity_margin) of its rating. grid_sim checks
  // the real limits.
  double frequency_margin = keyDefault("mpc", "frequency_margin");
  // The stated bound on a realized step's departure from the planned one (PlanVerifier.h's
  // MismatchSpec): the frequency rows and the plan check hold for every step within it.
  double mismatch_base_kw = keyDefault("mpc", "mismatch_base_kw");
  double gei_residual_kw = keyDefault("mpc", "gei_residual_kw");
  double passive_error_frac = keyDefault("mpc", "passive_error_frac");
  double mismatch_sigmas = keyDefault("mpc", "mismatch_sigmas");
  double capacity_margin = keyDefault("mpc", "capacity_margin");
  // Each plan's first interval is simulated (VSG dynamics) before it is sent and must
  // keep every frequency limit within (1 - verify_tolerance) of it, or it is repaired.
  double verify_tolerance = keyDefault("mpc", "verify_tolerance");
};

struct RuntimeSpec {
  double startup_deadline_s = keyDefault("runtime", "startup_deadline_s");
  double phase_deadline_s = keyDefault("runtime", "phase_deadline_s");
  double plan_deadline_s = keyDefault("runtime", "plan_deadline_s");
  double pacing_s = keyDefault("runtime", "pacing_s");
  // How long a house or the utility waits for grid_sim's clock to come back (a cut link,
  // a lease run out) before it gives up.
  double restart_grace_s = keyDefault("runtime", "restart_grace_s");
  // How long a starting house waits for its endpoints to match before it joins again.
  double join_wait_s = keyDefault("runtime", "join_wait_s");
};

struct Scenario {
  std::string source_file;
  std::string name;
  std::uint64_t seed = 1;
  SimSeconds start_s = 0;
  SimSeconds end_s = 0;
  int dt_s = 900;
  int horizon = 12;
  double gei_penetration_pct = 100;
  ControllerKind controller = ControllerKind::kGreedy;
  std::string feeder_file;
  std::string profiles_dir;
  TgSpec tg;
  Limits limits;
  SynchronismLimits synchronism;
  std::vector<GfmSpec> gfms;
  std::vector<PvSpec> pvs;
  std::vector<SwitchSpec> switches;
  std::vector<BlockSpec> blocks;
  std::vector<HouseSpec> houses;
  RuntimeSpec runtime;
  MpcSpec mpc;

  int steps() const { return static_cast<int>((end_s - start_s) / dt_s); }
  SimSeconds stepTime(int k) const { return start_s + SimSeconds{k} * dt_s; }
  int blockIndex(const std::string& name) const;  // -1 if none
  int blockOfBus(const std::string& bus) const;   // -1 if none
  const HouseSpec* house(int id) const;
  std::vector<int> houseIds() const;  // in the scenario's order
};

}  // namespace gei::scenario
