#pragma once
// The result of one black-start solve as plain data: per interval j = 1..N
// (index j-1) switch and block states, GFM set points and predicted frequency
// quantities, PV set points, house dispatch and pickups. firstStep() is what
// the controller applies now.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "utility_controller/milp/BlackStartInput.h"
#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/CbcAdapter.h"

namespace gei::milp {

enum class PlanSource { Milp, Fallback };

struct GfmPlan {
  std::string name;
  std::array<std::vector<double>, 3> p_kw, q_kvar;  // [phase][j-1]
  std::vector<double> f_hz, shift_hz, rocof_hz_per_s, nadir_dev_hz, e_kwh;
};

struct HousePlan {
  std::string id;
  bool has_gei = false;
  std::vector<double> dispatch_kw;  // served power; the GEI house's p_ref
  std::vector<bool> picked_up;      // connected (for GEI houses: block energized)
  std::vector<double> shed_kw;
};

struct BlackStartPlan {
  PlanSource source = PlanSource::Milp;
  std::string status;  // solver status or the fallback's reason
  int n = 0;
  std::int64_t dt_s = 900;
  SimSeconds t0_s = 0;
  double objective = 0.0;  // restored energy minus shed penalty, kWh
  std::vector<std::string> switch_names, block_names, pv_names;
  std::vector<std::vector<bool>> switch_closed;   // [switch][j-1]
  std::vector<std::vector<bool>> block_energized; // [block][j-1]
  std::vector<GfmPlan> gfms;
  std::vector<std::vector<double>> pv_kw;  // [pv][j-1]
  std::vector<HousePlan> houses;
  std::array<std::vector<double>, 3> tg_p_kw;

  // Restored house energy over the horizon (kWh).
  double servedEnergyKwh() const;

  struct Step {
    std::vector<std::pair<std::string, bool>> switch_closed;
    std::vector<std::pair<std::string, bool>> block_energized;
    struct Gfm {
      std::string name;
      double p_kw = 0.0, q_kvar = 0.0, f_hz = 0.0, shift_hz = 0.0;
    };
    std::vector<Gfm> gfms;
    std::vector<std::pair<std::string, double>> pv_kw;
    struct House {
      std::string id;
      bool picked_up = false;
      std::vector<double> p_ref_kw;  // the whole horizon, zeros while unserved
    };
    std::vector<House> houses;
  };
  Step firstStep() const;
};

// The plan read from a solved model.
BlackStartPlan extractPlan(const BlackStartInput& in, const BlackStartModel& model,
                           const SolveOutcome& outcome);

// Safe plan when no solution exists: present switch states kept, energized
// blocks stay energized (nothing new is energized), GEI houses in energized
// blocks at the previous plan's dispatch for the interval (zero without one),
// clamped to their ranges, passive houses keep their connection, PVs in
// energized blocks at their forecast, GFM shifts zero.
BlackStartPlan fallbackPlan(const BlackStartInput& in, const std::string& reason,
                            const BlackStartPlan* previous = nullptr);

// A MIP start for `model` from the previous step's plan shifted one interval
// (interval j of the new plan = interval j+1 of the old, the last repeated).
// Only integer columns are given; entries that contradict the new state are
// dropped (CBC completes or rejects the start).
std::vector<std::pair<int, double>> shiftedStart(const BlackStartInput& in, const BlackStartModel& model,
                                                 const BlackStartPlan& previous);

}  // namespace gei::milp
