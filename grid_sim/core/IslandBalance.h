#pragma once
// The power balance of each island without a network model: the GFMs (or the TG once
// joined) supply the island's metered house load less its PVs, shared among the GFMs in
// proportion to their ratings; their quasi-steady-state frequency follows from the
// droop (Drop_frequency) and their energy from the delivered power. This is the
// topology-level physics; the AC power flow and the VSG dynamics refine it.
#include <map>
#include <string>
#include <vector>

#include "common/scenario/Scenario.h"
#include "grid_sim/core/Topology.h"

namespace gei::gridsim {

struct GfmStatus {
  double p_kw = 0;
  double q_kvar = 0;
  double f_hz = 60;
  double f_shift_hz = 0;
  double energy_kwh = 0;
  double rocof_hz_s = 0;
  double nadir_hz = 60;
  bool over_rating = false;
};

struct PvStatus {
  double available_kw = 0;
  double p_kw = 0;
};

// Available PV power from irradiance: rated power scaled by GHI / 1000 W/m2 (STC), capped.
double pvAvailableKw(const scenario::PvSpec& pv, double ghi_w_m2);

class IslandBalance {
 public:
  explicit IslandBalance(const scenario::Scenario& s);
  // One interval of dt_s: meter_kw/kvar by house id (served houses only count),
  // PV availability by PV index, frequency shifts by GFM index.
  void advance(const Topology& topology, const std::map<int, std::pair<double, double>>& meter,
               const std::vector<double>& pv_available_kw, const std::vector<double>& f_shift_hz,
               int dt_s);
  const std::vector<GfmStatus>& gfms() const { return gfms_; }
  const std::vector<PvStatus>& pvs() const { return pvs_; }
  double tgPowerKw() const { return tg_p_kw_; }

 private:
  const scenario::Scenario& s_;
  std::vector<GfmStatus> gfms_;
  std::vector<PvStatus> pvs_;
  double tg_p_kw_ = 0;
};

}  // namespace gei::gridsim
