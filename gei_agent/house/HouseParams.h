#pragma once
// The private parameters of one house: envelope (3R-2C style RC network with four wall
// nodes and a room node, paper eqs. Wall_Thermal_Balance / Rule_thermal_balance_D),
// HVAC, battery, PV and load sizes. Never leaves the house's own process.
#include <array>
#include <cstdint>
#include <string>

namespace gei::house {

struct HouseParams {
  int house_id = 0;

  // --- PV (paper: 5-7 kW rooftop) ---
  double pv_rated_kw = 6.0;       // DC nameplate
  double pv_derate_frac = 0.85;   // inverter + soiling + temperature losses (PVWatts default ~0.86)

  // --- non-HVAC load (paper: peak 10-15 kW) ---
  double load_peak_kw = 12.0;     // multiplies the normalized day shape
  double power_factor = 0.95;     // of load and HVAC; GEI inverters supply it (geiMeterReactiveKvar)

  // --- envelope, GridLAB-D residential magnitudes (UA ~ 0.2-0.4 kW/K, air + furnishings
  // ~1-2 kWh/K, building mass ~10 kWh/K, internal gains a few hundred W) ---
  double room_heat_capacity_kwh_per_k = 1.5;                     // C_room
  std::array<double, 4> wall_heat_capacity_kwh_per_k{2.5, 2.5, 2.5, 2.5};  // C_wall,i
  // R_wall,i links the wall node to the room AND to the outdoor air (the paper uses the
  // same R on both sides), so wall i conducts 1/(2 R) room-to-outdoor.
  std::array<double, 4> wall_resistance_k_per_kw{10.0, 10.0, 10.0, 10.0};
  double window_resistance_k_per_kw = 16.0;                      // R_win (glazing + infiltration)
  double wall_solar_area_m2 = 25.0;   // Q_rad_wall = GHI * area (one facade)
  std::array<double, 4> wall_solar_weight{0.06, 0.045, 0.02, 0.045};  // w_wall,i: orientation x absorptance
  double window_solar_area_m2 = 15.0;  // Q_rad_win = GHI * area
  double window_solar_weight = 0.15;   // w_win: SHGC x vertical-to-horizontal irradiance factor
  double internal_gain_kw = 0.4;       // Q_int: occupants, appliances' heat

  // --- HVAC (paper: 3-5 kW electric) ---
  double hvac_rated_kw = 4.0;            // electric draw at rated heat flow and largest lift
  double hvac_rated_heat_kw = 12.0;      // |Q_hvac| limit = 3 x electric (a real COP of ~3)
  // Cooling only (hot July day): the setpoint is the supply-air temperature, kept below
  // the comfort band so that (T_hvac - T_room) < 0 and Q_hvac <= 0 give P_hvac >= 0.
  double hvac_setpoint_min_c = 10.0;
  double hvac_setpoint_max_c = 16.0;
  // Paper's 'COP' in P = (T_hvac - T_room) Q / (COP (273 + T_room)) is a model constant
  // (see hvacModelCop): chosen so that the largest lift at rated heat flow draws exactly
  // hvac_rated_kw, so P_hvac <= hvac_rated_kw everywhere in the feasible set.
  double comfort_min_c = 22.0;
  double comfort_max_c = 25.5;

  // --- battery (paper: 15-20 kWh, initial SoC 40-50 %) ---
  double battery_capacity_kwh = 17.5;
  double battery_initial_soc_frac = 0.45;
  double battery_soc_min_frac = 0.10;   // keeps the cells out of deep discharge
  double battery_soc_max_frac = 0.95;
  double battery_charge_max_kw = 5.0;     // ~0.3 C, like a Powerwall-class unit
  double battery_discharge_max_kw = 5.0;
  double battery_charge_eff = 0.95;       // one-way; ~90 % round trip
  double battery_discharge_eff = 0.95;
  double battery_ramp_kw_per_step = 3.0;  // |change of P_ch| and of |P_dis| per 15-min step

  // --- initial thermal state at the first step ---
  double initial_room_temp_c = 24.0;
  double initial_wall_temp_c = 27.0;
};

// The paper's COP constant that makes the largest lift (room at comfort_max, supply at
// setpoint_min) at rated heat flow draw exactly hvac_rated_kw.
double hvacModelCop(const HouseParams& p);

// Deterministic draw from (seed, house_id), identical on every platform (own hash and own
// 64-bit -> [0,1) mapping; no std distributions).
HouseParams drawHouseParams(std::uint64_t seed, int house_id);

// Throws gei::InputError naming `what`, the field and its expected range.
void validateHouseParams(const HouseParams& p, const std::string& what);

// JSON file with one key per field (the field names above); unknown keys are errors,
// missing keys keep the defaults. The result is validated.
HouseParams loadHouseParams(const std::string& path);
void saveHouseParams(const HouseParams& p, const std::string& path);

}  // namespace gei::house
