#include "gei_agent/house/HouseModel.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "gei_agent/house/Forecast.h"

namespace gei::house {
namespace {

std::string tag(const char* family, int j0) { return std::string(family) + "[k=" + std::to_string(j0 + 1) + "]"; }
std::string tag(const char* family, int i, int j0) {
  return std::string(family) + "[wall=" + std::to_string(i + 1) + ",k=" + std::to_string(j0 + 1) + "]";
}

double smoothAbs(double x) { return std::sqrt(x * x + kBatterySmoothingKw * kBatterySmoothingKw); }

}  // namespace

BatteryEnergyRoom batteryEnergyRoom(const HouseParams& p, const HouseState& s0, double dt_h) {
  const double e_min = p.battery_soc_min_frac * p.battery_capacity_kwh;
  const double e_max = p.battery_soc_max_frac * p.battery_capacity_kwh;
  BatteryEnergyRoom room;
  room.charge_kw = std::max(0.0, (e_max - s0.battery_energy_kwh) / (dt_h * p.battery_charge_eff));
  room.discharge_kw = std::max(0.0, (s0.battery_energy_kwh - e_min) * p.battery_discharge_eff / dt_h);
  return room;
}

HouseState initialState(const HouseParams& p) {
  HouseState s;
  s.wall_temp_c.fill(p.initial_wall_temp_c);
  s.room_temp_c = p.initial_room_temp_c;
  s.battery_energy_kwh = p.battery_initial_soc_frac * p.battery_capacity_kwh;
  return s;
}

static HorizonInputs inputsAt(const HouseParams& p, const DayProfiles& d, SimSeconds t_k, int n,
                              SimSeconds dt_s, bool forecast, std::uint64_t seed) {
  HorizonInputs in;
  in.t_k = t_k;
  in.dt_h = static_cast<double>(dt_s) / 3600.0;
  for (int j0 = 0; j0 < n; ++j0) {
    const SimSeconds t = t_k + j0 * dt_s;
    const double ghi_kw_m2 = d.ghiWm2(t) / 1000.0;
    in.temp_out_c.push_back(d.tempOutC(t));
    in.q_rad_wall_kw.push_back(ghi_kw_m2 * p.wall_solar_area_m2);
    in.q_rad_win_kw.push_back(ghi_kw_m2 * p.window_solar_area_m2);
    in.q_int_kw.push_back(p.internal_gain_kw);
    in.load_kw.push_back(loadKw(p, d, t, forecast, seed));
    in.pv_kw.push_back(pvKw(p, d, t, forecast, seed));
  }
  return in;
}

HorizonInputs forecastInputs(const HouseParams& p, const DayProfiles& d, SimSeconds t_k, int n,
                             SimSeconds dt_s) {
  return inputsAt(p, d, t_k, n, dt_s, true, 0);
}

HorizonInputs actualInputs(const HouseParams& p, const DayProfiles& d, SimSeconds t_k, SimSeconds dt_s,
                           std::uint64_t seed) {
  return inputsAt(p, d, t_k, 1, dt_s, false, seed);
}

void HousePlan::resize(int n) {
  const auto s = static_cast<std::size_t>(n);
  wall_temp_c.resize(s);
  for (auto* v : {&room_temp_c, &hvac_setpoint_c, &hvac_heat_kw, &hvac_kw, &battery_charge_kw,
                  &battery_discharge_kw, &battery_energy_kwh, &pv_factor, &load_factor, &pv_kw, &load_kw,
                  &net_kw}) {
    v->resize(s);
  }
}

double smoothChargeKw(double battery_kw) { return 0.5 * (battery_kw + smoothAbs(battery_kw)); }
double smoothDischargeKw(double battery_kw) { return 0.5 * (smoothAbs(battery_kw) - battery_kw); }

// Variables with their bounds. The bounds carry several of the paper's constraints:
// Rule_temperature_limit (setpoint), the comfort band on the room, Rule_E_LIMIT,
// Rule_charge_max / Rule_discharge_max (see addRuleChargeDischarge), and the factors of
// Rule_PV and Rule_load in [0.5, 1].
// The house's own forecast error (ForecastErrorSpec: load and PV) is kept inside the
// battery's power limits in every plan: the plant trims the battery to hold the meter at the
// dispatch (trimBatteryToMeter), and a battery planned at its limit absorbs a load below the
// forecast but not one above, an error that adds up over an island (docs/frequency.md).
static double trackingReserveKw(const HorizonInputs& in, int j0) {
  const ForecastErrorSpec err;
  const auto j = static_cast<std::size_t>(j0);
  return err.load_frac * in.load_kw[j] + err.pv_frac * in.pv_kw[j];
}

// P_bes's bounds in interval j0: the power limits less the smoothing and the tracking reserve.
struct PowerBounds {
  double lo = 0.0, hi = 0.0;
};
static PowerBounds batteryPowerBounds(const HouseParams& p, const HorizonInputs& in, int j0) {
  const double d = kBatterySmoothingKw;
  const double reserve = trackingReserveKw(in, j0);
  return {-std::max(0.0, p.battery_discharge_max_kw - d - reserve), std::max(0.0, p.battery_charge_max_kw - d - reserve)};
}

static void addVariables(HouseProblem& hp, const HouseParams& p, const HorizonInputs& in) {
  NlpModel& m = hp.model;
  for (int j0 = 0; j0 < hp.layout.n; ++j0) {
    const PowerBounds pb = batteryPowerBounds(p, in, j0);
    for (int i = 0; i < 4; ++i) m.addVar(tag("T_wall", i, j0), -30.0, 90.0);
    m.addVar(tag("T_room", j0), p.comfort_min_c, p.comfort_max_c);
    m.addVar(tag("T_hvac", j0), p.hvac_setpoint_min_c, p.hvac_setpoint_max_c);
    // Cooling only: heat flow into the room is negative, at most the rated heat flow.
    m.addVar(tag("Q_hvac", j0), -p.hvac_rated_heat_kw, 0.0);
    m.addVar(tag("P_hvac", j0), 0.0, p.hvac_rated_kw);
    m.addVar(tag("P_bes", j0), pb.lo, pb.hi);
    m.addVar(tag("E_bes", j0), p.battery_soc_min_frac * p.battery_capacity_kwh,
             p.battery_soc_max_frac * p.battery_capacity_kwh);
    m.addVar(tag("x_pv", j0), 0.5, 1.0);
    m.addVar(tag("x_load", j0), 0.5, 1.0);
    m.addVar(tag("P_GEI", j0), -200.0, 200.0);
  }
}

/// Wall_Thermal_Balance:
///   C_wall,i (T_wall,i[k] - T_wall,i[k-1]) / dt = (T_room[k] - T_wall,i[k]) / R_wall,i
///       + (T_out[k] - T_wall,i[k]) / R_wall,i + w_wall,i Q_rad,wall[k]
void addWallThermalBalance(HouseProblem& hp, const HouseParams& p, const HouseState& s0, const HorizonInputs& in) {
  NlpModel& m = hp.model;
  const HouseLayout& L = hp.layout;
  for (int j0 = 0; j0 < L.n; ++j0) {
    const auto j = static_cast<std::size_t>(j0);
    for (int i = 0; i < 4; ++i) {
      const auto si = static_cast<std::size_t>(i);
      const double c_dt = p.wall_heat_capacity_kwh_per_k[si] / in.dt_h;
      const double g = 1.0 / p.wall_resistance_k_per_kw[si];
      double rhs = g * in.temp_out_c[j] + p.wall_solar_weight[si] * in.q_rad_wall_kw[j];
      if (j0 == 0) rhs += c_dt * s0.wall_temp_c[si];
      const int r = m.addRow(tag("Wall_Thermal_Balance", i, j0), rhs, rhs);
      m.lin.push_back({r, L.var(j0, static_cast<HouseLayout::Field>(HouseLayout::kWall0 + i)), c_dt + 2.0 * g});
      if (j0 > 0) {
        m.lin.push_back({r, L.var(j0 - 1, static_cast<HouseLayout::Field>(HouseLayout::kWall0 + i)), -c_dt});
      }
      m.lin.push_back({r, L.var(j0, HouseLayout::kRoom), -g});
    }
  }
}

/// Rule_thermal_balance_D:
///   C_room (T_room[k] - T_room[k-1]) / dt = sum_i (T_wall,i[k] - T_room[k]) / R_wall,i
///       + (T_out[k] - T_room[k]) / R_win + w_win Q_rad,win[k] + Q_int[k] + Q_hvac[k]
void addRuleThermalBalanceD(HouseProblem& hp, const HouseParams& p, const HouseState& s0, const HorizonInputs& in) {
  NlpModel& m = hp.model;
  const HouseLayout& L = hp.layout;
  const double c_dt = p.room_heat_capacity_kwh_per_k / in.dt_h;
  const double g_win = 1.0 / p.window_resistance_k_per_kw;
  for (int j0 = 0; j0 < L.n; ++j0) {
    const auto j = static_cast<std::size_t>(j0);
    double rhs = g_win * in.temp_out_c[j] + p.window_solar_weight * in.q_rad_win_kw[j] + in.q_int_kw[j];
    if (j0 == 0) rhs += c_dt * s0.room_temp_c;
    const int r = m.addRow(tag("Rule_thermal_balance_D", j0), rhs, rhs);
    double g_sum = g_win;
    for (int i = 0; i < 4; ++i) {
      const double g = 1.0 / p.wall_resistance_k_per_kw[static_cast<std::size_t>(i)];
      g_sum += g;
      m.lin.push_back({r, L.var(j0, static_cast<HouseLayout::Field>(HouseLayout::kWall0 + i)), -g});
    }
    m.lin.push_back({r, L.var(j0, HouseLayout::kRoom), c_dt + g_sum});
    if (j0 > 0) m.lin.push_back({r, L.var(j0 - 1, HouseLayout::kRoom), -c_dt});
    m.lin.push_back({r, L.var(j0, HouseLayout::kHeat), -1.0});
  }
}

/// power of HVAC:  P_hvac = (T_hvac - T_room) / (COP (273 + T_room)) * Q_hvac,
/// written without the division (the denominator is > 0 on the feasible set) as
///   COP * P_hvac * (273 + T_room) - (T_hvac - T_room) * Q_hvac = 0,
/// a sum of bilinear terms with constant second derivatives.
void addPowerOfHvac(HouseProblem& hp, const HouseParams& p) {
  NlpModel& m = hp.model;
  const HouseLayout& L = hp.layout;
  const double cop = hvacModelCop(p);
  for (int j0 = 0; j0 < L.n; ++j0) {
    const int r = m.addRow(tag("power_of_HVAC", j0), 0.0, 0.0);
    const int ph = L.var(j0, HouseLayout::kHvacKw), tr = L.var(j0, HouseLayout::kRoom);
    const int th = L.var(j0, HouseLayout::kSetpoint), qh = L.var(j0, HouseLayout::kHeat);
    m.lin.push_back({r, ph, cop * 273.0});
    m.bilin.push_back({r, ph, tr, cop});
    m.bilin.push_back({r, th, qh, -1.0});
    m.bilin.push_back({r, tr, qh, 1.0});
  }
}

/// Rule_E:  E[k] = E[k-1] + dt (eta_C P_C[k] - P_D[k] / eta_D)
///
/// Rule_charge_discharge (beta_C + beta_D <= 1) and Rule_charge_max / Rule_discharge_max:
/// instead of two powers and two binaries we use ONE net battery power P_b (charge > 0)
/// and split it by construction: P_C = (P_b + s)/2, P_D = (s - P_b)/2 with
/// s = sqrt(P_b^2 + delta^2), a smoothing of |P_b| (delta = 1 W). Then P_C * P_D = delta^2/4,
/// so min(P_C, P_D) <= delta/2 = 0.5 W: the exclusion holds in every problem, including
/// the upper bound and tracking ones, which WOULD exploit simultaneous charge and discharge
/// to burn energy if the two powers were free (house.md). A complementarity constraint
/// with a relaxation driven to zero would need a sequence of solves and violates the
/// constraint qualifications Ipopt relies on; enumerating the 2^N modes is out of reach.
/// The smoothing is concave with curvature (eta_C - 1/eta_D)/(2 delta) ~ -50 /kW, mild for
/// Ipopt, and its energy error is at most dt * 0.05 * delta per interval (~1e-5 kWh).
/// Power limits become bounds on P_b (addVariables): -(P_D,max - delta) <= P_b <= P_C,max - delta.
void addRuleE(HouseProblem& hp, const HouseParams& p, const HouseState& s0, const HorizonInputs& in) {
  NlpModel& m = hp.model;
  const HouseLayout& L = hp.layout;
  const double a = 0.5 * (p.battery_charge_eff + 1.0 / p.battery_discharge_eff);
  const double b = 0.5 * (p.battery_charge_eff - 1.0 / p.battery_discharge_eff);
  for (int j0 = 0; j0 < L.n; ++j0) {
    const double rhs = j0 == 0 ? s0.battery_energy_kwh : 0.0;
    const int r = m.addRow(tag("Rule_E", j0), rhs, rhs);
    m.lin.push_back({r, L.var(j0, HouseLayout::kEnergy), 1.0});
    if (j0 > 0) m.lin.push_back({r, L.var(j0 - 1, HouseLayout::kEnergy), -1.0});
    m.lin.push_back({r, L.var(j0, HouseLayout::kBatteryKw), -in.dt_h * a});
    m.sabs.push_back({r, L.var(j0, HouseLayout::kBatteryKw), -in.dt_h * b});
  }
}

/// Rule_charge_rate_max and Rule_discharge_rate_max:
///   -dP_C,max <= P_C[k] - P_C[k-1] <= dP_C,max,  -dP_D,max <= P_D[k] - P_D[k-1] <= dP_D,max.
/// Written on the net power instead: |P_b[k] - P_b[k-1]| <= min(dP_C,max, dP_D,max), one
/// linear row per interval. Since P_C = max(P_b, 0) and P_D = max(-P_b, 0) are 1-Lipschitz
/// in P_b, every plan meeting it meets both of the paper's limits (a conservative inner
/// approximation, stricter only when the battery swaps between charging and discharging).
/// The split form (differences of the smoothed |P_b|, curvature ~1/delta) made Ipopt stall
/// at the iteration limit on about a quarter of the lower-bound solves.
void addRuleChargeDischargeRateMax(HouseProblem& hp, const HouseParams& p, const HouseState& s0,
                                   const HorizonInputs& in) {
  NlpModel& m = hp.model;
  const HouseLayout& L = hp.layout;
  for (int j0 = 0; j0 < L.n; ++j0) {
    // The interval operated now keeps the tracking reserve inside the ramp from the battery's
    // actual power too (later intervals are planned again from theirs).
    const double ramp_kw = std::max(0.0, p.battery_ramp_kw_per_step - (j0 == 0 ? trackingReserveKw(in, 0) : 0.0));
    const double prev_kw = j0 == 0 ? s0.battery_charge_kw - s0.battery_discharge_kw : 0.0;
    double lo = prev_kw - ramp_kw, hi = prev_kw + ramp_kw;
    if (j0 == 0) {
      // A battery the ramp would carry past an energy limit stops at it (as in plantStep):
      // without this a battery trimmed onto its floor while discharging made every NLP of
      // the next step infeasible. Nor may the reserve's narrower ramp leave a battery trimmed
      // to its full power outside its reserved bounds. 10 W inside, for the smoothed |P_b|.
      const BatteryEnergyRoom room = batteryEnergyRoom(p, s0, in.dt_h);
      const PowerBounds pb = batteryPowerBounds(p, in, 0);
      constexpr double kInsideKw = 0.01;
      hi = std::max({hi, -room.discharge_kw + kInsideKw, pb.lo + kInsideKw});
      lo = std::min({lo, room.charge_kw - kInsideKw, pb.hi - kInsideKw});
    }
    const int r = m.addRow(tag("Rule_charge_discharge_rate_max", j0), lo, hi);
    m.lin.push_back({r, L.var(j0, HouseLayout::kBatteryKw), 1.0});
    if (j0 > 0) m.lin.push_back({r, L.var(j0 - 1, HouseLayout::kBatteryKw), -1.0});
  }
}

/// lGEI POWER:  P_GEI = P_C - P_D - P_PV + P_load + P_hvac, with Rule_PV
/// (P_PV = P~PV x_PV) and Rule_load (P_load = P~load x_load); P_C - P_D = P_b exactly.
void addLgeiPower(HouseProblem& hp, const HorizonInputs& in) {
  NlpModel& m = hp.model;
  const HouseLayout& L = hp.layout;
  for (int j0 = 0; j0 < L.n; ++j0) {
    const auto j = static_cast<std::size_t>(j0);
    const int r = m.addRow(tag("lGEI_POWER", j0), 0.0, 0.0);
    m.lin.push_back({r, L.var(j0, HouseLayout::kNetKw), 1.0});
    m.lin.push_back({r, L.var(j0, HouseLayout::kBatteryKw), -1.0});
    m.lin.push_back({r, L.var(j0, HouseLayout::kPvFactor), in.pv_kw[j]});
    m.lin.push_back({r, L.var(j0, HouseLayout::kLoadFactor), -in.load_kw[j]});
    m.lin.push_back({r, L.var(j0, HouseLayout::kHvacKw), -1.0});
  }
}

/// upper bound: max sum_k P_GEI[k];  lower bound: min sum_k P_GEI[k];
/// GEI_model: min sum_k (1 - beta) P_GEI[k] + beta (P_GEI[k] - P_ref[k])^2.
/// In tracking a tiny tie-break (1e-4 per unit of curtailment squared) prefers serving
/// the load and using the PV among the many plans that track equally well.
///
/// In all three a tie-break of 1e-6 per K^2 pulls the supply setpoint toward the middle
/// of its range: when the optimum switches the HVAC off (Q_hvac = 0) the setpoint has no
/// effect at all, and that flat direction left Ipopt wandering until its iteration limit
/// on many lower-bound solves. Its effect on the objective is below 1e-4 kW.
void addObjective(HouseProblem& hp, HouseObjective objective, const std::vector<double>* ref_kw,
                  double setpoint_mid_c) {
  NlpModel& m = hp.model;
  const HouseLayout& L = hp.layout;
  for (int j0 = 0; j0 < L.n; ++j0) {
    m.obj_sq.push_back({L.var(j0, HouseLayout::kSetpoint), 1e-6, setpoint_mid_c});
    const auto net = static_cast<std::size_t>(L.var(j0, HouseLayout::kNetKw));
    switch (objective) {
      case HouseObjective::kUpperBound: m.obj_lin[net] = -1.0; break;
      case HouseObjective::kLowerBound: m.obj_lin[net] = 1.0; break;
      case HouseObjective::kTrack:
        m.obj_sq.push_back({static_cast<int>(net), 1.0, (*ref_kw)[static_cast<std::size_t>(j0)]});
        m.obj_sq.push_back({L.var(j0, HouseLayout::kLoadFactor), 1e-4, 1.0});
        m.obj_sq.push_back({L.var(j0, HouseLayout::kPvFactor), 1e-4, 1.0});
        break;
    }
  }
}

HouseProblem buildHouseProblem(const HouseParams& p, const HouseState& s0, const HorizonInputs& in,
                               HouseObjective objective, const std::vector<double>* ref_kw) {
  HouseProblem hp;
  hp.layout.n = in.size();
  hp.model.smooth_delta = kBatterySmoothingKw;
  addVariables(hp, p, in);
  addWallThermalBalance(hp, p, s0, in);
  addRuleThermalBalanceD(hp, p, s0, in);
  addPowerOfHvac(hp, p);
  addRuleE(hp, p, s0, in);
  addRuleChargeDischargeRateMax(hp, p, s0, in);
  addLgeiPower(hp, in);
  if (objective == HouseObjective::kTrack && (ref_kw == nullptr || ref_kw->size() != in.temp_out_c.size())) {
    objective = HouseObjective::kLowerBound;  // callers validate; never index out of range
  }
  addObjective(hp, objective, ref_kw, 0.5 * (p.hvac_setpoint_min_c + p.hvac_setpoint_max_c));
  // Row successors from the names ("family[...k=J]" -> "family[...k=J+1]").
  std::map<std::string, int> by_name;
  for (int r = 0; r < hp.model.numRows(); ++r) by_name[hp.model.row_names[static_cast<std::size_t>(r)]] = r;
  hp.row_next.resize(static_cast<std::size_t>(hp.model.numRows()));
  for (int r = 0; r < hp.model.numRows(); ++r) {
    const std::string& name = hp.model.row_names[static_cast<std::size_t>(r)];
    const auto pos = name.rfind("k=");
    const int j = std::stoi(name.substr(pos + 2));
    const auto it = by_name.find(name.substr(0, pos + 2) + std::to_string(j + 1) + "]");
    hp.row_next[static_cast<std::size_t>(r)] = it == by_name.end() ? r : it->second;
  }
  return hp;
}

NlpPoint shiftPoint(const HouseProblem& hp, const NlpPoint& prev) {
  const auto n = static_cast<std::size_t>(hp.model.numVars());
  const auto m = static_cast<std::size_t>(hp.model.numRows());
  if (prev.x.size() != n || (prev.hasDuals() && (prev.lambda.size() != m || prev.z_lo.size() != n))) return {};
  NlpPoint out = prev;
  const int per = HouseLayout::kFields;
  for (std::size_t k = 0; k + static_cast<std::size_t>(per) < n; ++k) {
    out.x[k] = prev.x[k + static_cast<std::size_t>(per)];
    if (prev.hasDuals()) {
      out.z_lo[k] = prev.z_lo[k + static_cast<std::size_t>(per)];
      out.z_hi[k] = prev.z_hi[k + static_cast<std::size_t>(per)];
    }
  }
  if (prev.hasDuals()) {
    for (std::size_t r = 0; r < m; ++r) out.lambda[r] = prev.lambda[static_cast<std::size_t>(hp.row_next[r])];
  }
  for (std::size_t k = 0; k < n; ++k) out.x[k] = std::clamp(out.x[k], hp.model.x_lo[k], hp.model.x_hi[k]);
  return out;
}

HousePlan extractPlan(const HouseProblem& hp, const std::vector<double>& x, const HorizonInputs& in) {
  const HouseLayout& L = hp.layout;
  HousePlan plan;
  plan.resize(L.n);
  for (int j0 = 0; j0 < L.n; ++j0) {
    const auto j = static_cast<std::size_t>(j0);
    auto v = [&](HouseLayout::Field f) { return x[static_cast<std::size_t>(L.var(j0, f))]; };
    for (int i = 0; i < 4; ++i) {
      plan.wall_temp_c[j][static_cast<std::size_t>(i)] = v(static_cast<HouseLayout::Field>(HouseLayout::kWall0 + i));
    }
    plan.room_temp_c[j] = v(HouseLayout::kRoom);
    plan.hvac_setpoint_c[j] = v(HouseLayout::kSetpoint);
    plan.hvac_heat_kw[j] = v(HouseLayout::kHeat);
    plan.hvac_kw[j] = v(HouseLayout::kHvacKw);
    const double pb = v(HouseLayout::kBatteryKw);
    plan.battery_charge_kw[j] = std::max(pb, 0.0);
    plan.battery_discharge_kw[j] = std::max(-pb, 0.0);
    plan.battery_energy_kwh[j] = v(HouseLayout::kEnergy);
    plan.pv_factor[j] = v(HouseLayout::kPvFactor);
    plan.load_factor[j] = v(HouseLayout::kLoadFactor);
    plan.pv_kw[j] = in.pv_kw[j] * plan.pv_factor[j];
    plan.load_kw[j] = in.load_kw[j] * plan.load_factor[j];
    plan.net_kw[j] = v(HouseLayout::kNetKw);
  }
  return plan;
}

std::vector<double> startPoint(const HouseProblem& hp, const HouseParams& p, const HouseState& s0,
                               const HorizonInputs& in, const HousePlan* guess) {
  const HouseLayout& L = hp.layout;
  std::vector<double> x(static_cast<std::size_t>(hp.model.numVars()));
  const double cop = hvacModelCop(p);
  for (int j0 = 0; j0 < L.n; ++j0) {
    const auto j = static_cast<std::size_t>(j0);
    auto set = [&](HouseLayout::Field f, double val) {
      const auto k = static_cast<std::size_t>(L.var(j0, f));
      x[k] = std::clamp(val, hp.model.x_lo[k], hp.model.x_hi[k]);
    };
    const bool g = guess != nullptr && guess->size() > j0;
    for (int i = 0; i < 4; ++i) {
      const auto si = static_cast<std::size_t>(i);
      set(static_cast<HouseLayout::Field>(HouseLayout::kWall0 + i), g ? guess->wall_temp_c[j][si] : s0.wall_temp_c[si]);
    }
    const double tr = std::clamp(g ? guess->room_temp_c[j] : s0.room_temp_c, p.comfort_min_c, p.comfort_max_c);
    const double th = g ? guess->hvac_setpoint_c[j] : 0.5 * (p.hvac_setpoint_min_c + p.hvac_setpoint_max_c);
    const double qh = g ? guess->hvac_heat_kw[j] : -0.5 * p.hvac_rated_heat_kw;
    set(HouseLayout::kRoom, tr);
    set(HouseLayout::kSetpoint, th);
    set(HouseLayout::kHeat, qh);
    set(HouseLayout::kHvacKw, (th - tr) * qh / (cop * (273.0 + tr)));
    const double pb = g ? guess->battery_charge_kw[j] - guess->battery_discharge_kw[j] : 0.0;
    set(HouseLayout::kBatteryKw, pb);
    set(HouseLayout::kEnergy, g ? guess->battery_energy_kwh[j] : s0.battery_energy_kwh);
    set(HouseLayout::kPvFactor, g ? guess->pv_factor[j] : 0.75);
    set(HouseLayout::kLoadFactor, g ? guess->load_factor[j] : 0.75);
    const auto at = [&](HouseLayout::Field f) { return x[static_cast<std::size_t>(L.var(j0, f))]; };
    set(HouseLayout::kNetKw, at(HouseLayout::kBatteryKw) + at(HouseLayout::kHvacKw) -
                                 in.pv_kw[j] * at(HouseLayout::kPvFactor) + in.load_kw[j] * at(HouseLayout::kLoadFactor));
  }
  return x;
}

}  // namespace gei::house
