#pragma once
// The paper's house model over the horizon (eqs. Wall_Thermal_Balance .. Rule_load and
// lGEI POWER) as an NlpModel, and the three objectives (upper bound, lower bound,
// GEI_model). Interval j = 1..N spans [t_k + (j-1) dt, t_k + j dt); states indexed j are
// at the END of interval j (backward Euler, as the paper writes it).
#include <array>
#include <vector>

#include "common/core/SimTime.h"
#include "common/profiles/DayProfiles.h"
#include "gei_agent/house/HouseParams.h"
#include "gei_agent/house/NlpModel.h"
#include "gei_agent/house/NlpSolver.h"

namespace gei::house {

// The day's weather and load shape are shared with grid_sim and the utility (common/profiles).
using profiles::DayProfiles;
using profiles::loadDayProfiles;

// Plant state at the start of an interval.
struct HouseState {
  std::array<double, 4> wall_temp_c{};
  double room_temp_c = 24.0;
  double battery_energy_kwh = 0.0;
  double battery_charge_kw = 0.0;     // of the previous interval, for the ramp limits
  double battery_discharge_kw = 0.0;
};
HouseState initialState(const HouseParams& p);

// The most the battery can charge and discharge over an interval of dt_h from state s0 before
// it reaches its energy limits (kW, >= 0). A battery at a limit stops there whatever its
// ramp rate (its BMS cuts it off): the plant and the plans both take it so.
struct BatteryEnergyRoom {
  double charge_kw = 0.0, discharge_kw = 0.0;
};
BatteryEnergyRoom batteryEnergyRoom(const HouseParams& p, const HouseState& s0, double dt_h);

// Exogenous inputs per interval (forecasts when planning, actuals in the plant).
struct HorizonInputs {
  SimSeconds t_k = 0;
  double dt_h = 0.25;
  std::vector<double> temp_out_c, q_rad_wall_kw, q_rad_win_kw, q_int_kw, load_kw, pv_kw;
  int size() const { return static_cast<int>(temp_out_c.size()); }
};
HorizonInputs forecastInputs(const HouseParams& p, const DayProfiles& d, SimSeconds t_k, int n,
                             SimSeconds dt_s);
// One interval of actual inputs (seeded error on load and PV).
HorizonInputs actualInputs(const HouseParams& p, const DayProfiles& d, SimSeconds t_k, SimSeconds dt_s,
                           std::uint64_t seed);

// A trajectory over the horizon; index j-1 holds interval j.
struct HousePlan {
  std::vector<std::array<double, 4>> wall_temp_c;
  std::vector<double> room_temp_c, hvac_setpoint_c, hvac_heat_kw, hvac_kw;
  std::vector<double> battery_charge_kw, battery_discharge_kw, battery_energy_kwh;
  std::vector<double> pv_factor, load_factor, pv_kw, load_kw, net_kw;
  int size() const { return static_cast<int>(net_kw.size()); }
  void resize(int n);
};

enum class HouseObjective {
  kUpperBound,  // max sum P_GEI (eq. upper bound)
  kLowerBound,  // min sum P_GEI (eq. lower bound; also GEI_model with beta_GEI = 0)
  kTrack        // min sum (P_GEI - P_ref)^2 (GEI_model with beta_GEI = 1)
};

// Battery split smoothing (see addRuleChargeDischarge): |x| ~ sqrt(x^2 + delta^2).
inline constexpr double kBatterySmoothingKw = 1e-3;

// Variable layout: 13 variables per interval.
struct HouseLayout {
  enum Field { kWall0 = 0, kRoom = 4, kSetpoint, kHeat, kHvacKw, kBatteryKw, kEnergy, kPvFactor,
               kLoadFactor, kNetKw, kFields };
  int n = 0;
  int var(int j0, Field f) const { return j0 * kFields + f; }  // j0 = j - 1
};

struct HouseProblem {
  NlpModel model;
  HouseLayout layout;
  std::vector<int> row_next;  // the same row one interval later (itself for the last interval)
};

// The previous step's primal-dual point moved one interval earlier (last interval
// repeated): the warm start for this step's solve of the same problem.
NlpPoint shiftPoint(const HouseProblem& hp, const NlpPoint& prev);

// Builds the model; ref_kw (size N) is required for kTrack.
HouseProblem buildHouseProblem(const HouseParams& p, const HouseState& s0, const HorizonInputs& in,
                               HouseObjective objective, const std::vector<double>* ref_kw);

// Constraint families, one per paper equation label (each documented in the .cpp).
void addWallThermalBalance(HouseProblem& hp, const HouseParams& p, const HouseState& s0, const HorizonInputs& in);
void addRuleThermalBalanceD(HouseProblem& hp, const HouseParams& p, const HouseState& s0, const HorizonInputs& in);
void addPowerOfHvac(HouseProblem& hp, const HouseParams& p);
void addRuleE(HouseProblem& hp, const HouseParams& p, const HouseState& s0, const HorizonInputs& in);
void addRuleChargeDischargeRateMax(HouseProblem& hp, const HouseParams& p, const HouseState& s0,
                                   const HorizonInputs& in);
void addLgeiPower(HouseProblem& hp, const HorizonInputs& in);
void addObjective(HouseProblem& hp, HouseObjective objective, const std::vector<double>* ref_kw,
                  double setpoint_mid_c);

// Smoothed split of a net battery power into charge and discharge (both >= 0).
double smoothChargeKw(double battery_kw);
double smoothDischargeKw(double battery_kw);

// Reads the trajectory from a solution vector; charge/discharge are the exact split
// max(+-P_b, 0) of the net battery power, energy as solved.
HousePlan extractPlan(const HouseProblem& hp, const std::vector<double>& x, const HorizonInputs& in);
// Initial point from a plan (e.g. the previous step's shifted), or nullptr for a neutral one.
std::vector<double> startPoint(const HouseProblem& hp, const HouseParams& p, const HouseState& s0,
                               const HorizonInputs& in, const HousePlan* guess);

}  // namespace gei::house
