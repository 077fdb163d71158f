#pragma once
// Plain-data views of what crosses process boundaries, used by the models and policies
// so that they never see DDS types. The processes convert to and from the IDL types.
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "common/core/SimTime.h"

namespace gei::state {

struct GfmReading {
  std::string name;
  double p_kw = 0;
  double q_kvar = 0;
  double f_hz = 60;
  double soc = 0;
  double energy_kwh = 0;
  double rocof_hz_s = 0;
  double nadir_hz = 60;
  bool tripped = false;  // out of service (its battery reached its floor)
  double loss_kw = 0;    // its share of its island's network losses, inside p_kw
};

// The state of the feeder at the start of a step (GridState).
struct GridSnapshot {
  int step = 0;
  SimSeconds time_s = 0;
  bool tg_available = false;
  bool tg_connected = false;
  std::vector<bool> switch_closed;    // by scenario switch index
  std::vector<bool> block_energized;  // by scenario block index
  std::vector<int> block_island;      // -1 when de-energized
  std::vector<GfmReading> gfms;       // by scenario GFM index
  std::vector<int> served_houses;     // sorted ids
};

// One house's range (FlexibilityRange), net kW for intervals 1..N.
struct FlexRange {
  std::vector<double> lower_kw;
  std::vector<double> upper_kw;
  bool fallback = false;
};

// What a policy decides at a step (the first step of its plan).
struct PlanDecision {
  std::vector<std::string> close_switches;
  struct Gfm {
    std::string name;
    double v_ref_pu = 1.0;
    double f_shift_hz = 0;
    double p_kw = 0;
    double mismatch_kw = std::numeric_limits<double>::quiet_NaN();  // the stated bound on |realized - planned output| (StepMismatch.h)
  };
  std::vector<Gfm> gfms;
  std::map<std::string, double> pv_max_kw;           // by PV name
  std::vector<int> served_houses;                    // sorted ids, after this step's pickups
  std::map<int, std::vector<double>> dispatch_kw;    // served houses' p_ref[N]
  bool fallback = false;
  double solve_s = 0;
  double gap = 0;
  double objective = 0;
  int repairs = 0;  // re-solves after the first interval failed the frequency check
};

}  // namespace gei::state
