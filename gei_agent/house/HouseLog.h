#pragma once
// The house's private log: one row per step, written by the agent into the run folder.
// Never sent over DDS.
#include <array>
#include <string>
#include <vector>

#include "common/core/SimTime.h"

namespace gei::house {

struct HouseLogRow {
  int house_id = 0;
  SimSeconds t_s = 0;
  bool served = false;
  std::string mode;            // "track" | "min_consumption"
  std::string op_source;       // "solved" | "previous_shifted" | "safe_controller"
  std::string range_source;    // "solved" | "previous_shifted" | "passive"
  std::string dispatch_status; // "none" | "ok" | "clipped" | "rejected: ..."
  double room_temp_c = 0.0;    // at the end of the interval
  std::array<double, 4> wall_temp_c{};
  double hvac_setpoint_c = 0.0, hvac_heat_kw = 0.0, hvac_kw = 0.0;
  double battery_charge_kw = 0.0, battery_discharge_kw = 0.0, battery_energy_kwh = 0.0;
  double pv_kw = 0.0, load_kw = 0.0, net_kw = 0.0, q_kvar = 0.0;
  double planned_net_kw = 0.0;   // interval 1 of the operation plan (forecast)
  double range_lower_kw = 0.0, range_upper_kw = 0.0;  // interval 1 of this step's range
  double dispatch_kw = 0.0;      // interval 1 of the dispatch used (NaN when none)
  double solve_ms = 0.0;         // wall time of the three solves this step (for benchmarks only)
  int iterations = 0;            // Ipopt iterations, three solves
};

std::string houseLogCsvHeader();
std::string houseLogCsvLine(const HouseLogRow& row);
// Writes header + rows; throws gei::InputError when the file cannot be written.
void writeHouseLogCsv(const std::string& path, const std::vector<HouseLogRow>& rows);

}  // namespace gei::house
