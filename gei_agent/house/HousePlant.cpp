#include "gei_agent/house/HousePlant.h"

#include <algorithm>
#include <cmath>

#include "gei_agent/house/Forecast.h"

namespace gei::house {
namespace {

// The implicit (backward Euler) thermal step is linear: T_room = (B + Q_hvac) / A, walls
// follow from T_room. Returns A and B for interval j0.
struct RoomLinear {
  double a = 0.0, b = 0.0;
  std::array<double, 4> wall_alpha{}, wall_beta{};
};

RoomLinear roomLinear(const HouseParams& p, const HouseState& s0, const HorizonInputs& in, int j0) {
  const auto j = static_cast<std::size_t>(j0);
  RoomLinear L;
  const double c_r = p.room_heat_capacity_kwh_per_k / in.dt_h;
  const double g_win = 1.0 / p.window_resistance_k_per_kw;
  L.a = c_r + g_win;
  L.b = c_r * s0.room_temp_c + g_win * in.temp_out_c[j] + p.window_solar_weight * in.q_rad_win_kw[j] +
        in.q_int_kw[j];
  for (std::size_t i = 0; i < 4; ++i) {
    const double c_w = p.wall_heat_capacity_kwh_per_k[i] / in.dt_h;
    const double g = 1.0 / p.wall_resistance_k_per_kw[i];
    // wall: (c_w + 2g) T_w = c_w T_w0 + g T_room + g T_out + w Q_rad
    L.wall_alpha[i] = (c_w * s0.wall_temp_c[i] + g * in.temp_out_c[j] + p.wall_solar_weight[i] * in.q_rad_wall_kw[j]) /
                      (c_w + 2.0 * g);
    L.wall_beta[i] = g / (c_w + 2.0 * g);
    L.a += g - g * L.wall_beta[i];
    L.b += g * L.wall_alpha[i];
  }
  return L;
}

}  // namespace

HouseCommand firstCommand(const HousePlan& plan) {
  HouseCommand c;
  c.hvac_setpoint_c = plan.hvac_setpoint_c.at(0);
  c.hvac_heat_kw = plan.hvac_heat_kw.at(0);
  c.battery_kw = plan.battery_charge_kw.at(0) - plan.battery_discharge_kw.at(0);
  c.pv_factor = plan.pv_factor.at(0);
  c.load_factor = plan.load_factor.at(0);
  return c;
}

PlantStep plantStep(const HouseParams& p, const HouseState& s0, const HorizonInputs& in, int j0,
                    const HouseCommand& cmd) {
  const auto j = static_cast<std::size_t>(j0);
  PlantStep out;
  const double q_hvac = std::clamp(std::isfinite(cmd.hvac_heat_kw) ? cmd.hvac_heat_kw : 0.0, -p.hvac_rated_heat_kw, 0.0);
  const double t_hvac = std::clamp(std::isfinite(cmd.hvac_setpoint_c) ? cmd.hvac_setpoint_c : p.hvac_setpoint_max_c,
                                   p.hvac_setpoint_min_c, p.hvac_setpoint_max_c);
  const RoomLinear L = roomLinear(p, s0, in, j0);
  const double t_room = (L.b + q_hvac) / L.a;
  out.next.room_temp_c = t_room;
  for (std::size_t i = 0; i < 4; ++i) out.next.wall_temp_c[i] = L.wall_alpha[i] + L.wall_beta[i] * t_room;
  out.hvac_kw = (t_hvac - t_room) * q_hvac / (hvacModelCop(p) * (273.0 + t_room));

  // Battery: exact split, clipped to power, ramp and energy limits.
  const double pb = std::isfinite(cmd.battery_kw) ? cmd.battery_kw : 0.0;
  const double e_min = p.battery_soc_min_frac * p.battery_capacity_kwh;
  const double e_max = p.battery_soc_max_frac * p.battery_capacity_kwh;
  const BatteryEnergyRoom room = batteryEnergyRoom(p, s0, in.dt_h);
  double pc = std::max(pb, 0.0), pd = std::max(-pb, 0.0);
  pc = std::min({pc, p.battery_charge_max_kw, s0.battery_charge_kw + p.battery_ramp_kw_per_step, room.charge_kw});
  pd = std::min({pd, p.battery_discharge_max_kw, s0.battery_discharge_kw + p.battery_ramp_kw_per_step, room.discharge_kw});
  // Ramping down is limited too: a plant coming from a large power cannot drop to zero at
  // once, except at an energy limit, where the battery stops (no energy from nowhere).
  pc = std::max(pc, pd > 0.0 ? 0.0 : std::clamp(s0.battery_charge_kw - p.battery_ramp_kw_per_step, 0.0, room.charge_kw));
  pd = std::max(pd, pc > 0.0 ? 0.0 : std::clamp(s0.battery_discharge_kw - p.battery_ramp_kw_per_step, 0.0, room.discharge_kw));
  out.battery_charge_kw = pc;
  out.battery_discharge_kw = pd;
  out.next.battery_charge_kw = pc;
  out.next.battery_discharge_kw = pd;
  out.next.battery_energy_kwh =
      std::clamp(s0.battery_energy_kwh + in.dt_h * (p.battery_charge_eff * pc - pd / p.battery_discharge_eff), e_min,
                 e_max);

  out.pv_kw = in.pv_kw[j] * std::clamp(cmd.pv_factor, 0.5, 1.0);
  out.load_kw = in.load_kw[j] * std::clamp(cmd.load_factor, 0.5, 1.0);
  out.net_kw = pc - pd - out.pv_kw + out.load_kw + out.hvac_kw;
  out.q_kvar = geiMeterReactiveKvar(p, out.load_kw, out.hvac_kw, out.pv_kw, pc - pd);
  return out;
}

HouseCommand trimBatteryToMeter(const HouseParams& p, const HouseState& s0, const HorizonInputs& actual,
                                const HouseCommand& cmd, double target_net_kw) {
  const PlantStep open_loop = plantStep(p, s0, actual, 0, cmd);
  HouseCommand trimmed = cmd;
  // The meter is linear in the battery's power between its limits: one correction is exact.
  trimmed.battery_kw = open_loop.battery_charge_kw - open_loop.battery_discharge_kw - (open_loop.net_kw - target_net_kw);
  return trimmed;
}

HouseCommand safeCommand(const HouseParams& p, const HouseState& s0, const HorizonInputs& in, int j0) {
  HouseCommand c;
  c.hvac_setpoint_c = p.hvac_setpoint_max_c;
  const double target_c = std::clamp(s0.room_temp_c, p.comfort_min_c + 0.3, p.comfort_max_c - 0.3);
  const RoomLinear L = roomLinear(p, s0, in, j0);
  c.hvac_heat_kw = std::clamp(L.a * target_c - L.b, -p.hvac_rated_heat_kw, 0.0);
  // Toward idle as fast as the ramp allows (plantStep enforces the ramp).
  c.battery_kw = 0.0;
  c.pv_factor = 1.0;
  c.load_factor = 1.0;
  return c;
}

namespace {

// The plant simulated over the horizon (forecast inputs) under command(j0, state).
template <class CommandOf>
HousePlan simulatePlan(const HouseParams& p, const HouseState& s0, const HorizonInputs& in, CommandOf command) {
  HousePlan plan;
  plan.resize(in.size());
  HouseState s = s0;
  for (int j0 = 0; j0 < in.size(); ++j0) {
    const auto j = static_cast<std::size_t>(j0);
    const HouseCommand c = command(j0, s);
    const PlantStep st = plantStep(p, s, in, j0, c);
    plan.wall_temp_c[j] = st.next.wall_temp_c;
    plan.room_temp_c[j] = st.next.room_temp_c;
    plan.hvac_setpoint_c[j] = c.hvac_setpoint_c;
    plan.hvac_heat_kw[j] = std::clamp(c.hvac_heat_kw, -p.hvac_rated_heat_kw, 0.0);
    plan.hvac_kw[j] = st.hvac_kw;
    plan.battery_charge_kw[j] = st.battery_charge_kw;
    plan.battery_discharge_kw[j] = st.battery_discharge_kw;
    plan.battery_energy_kwh[j] = st.next.battery_energy_kwh;
    plan.pv_factor[j] = std::clamp(c.pv_factor, 0.5, 1.0);
    plan.load_factor[j] = std::clamp(c.load_factor, 0.5, 1.0);
    plan.pv_kw[j] = st.pv_kw;
    plan.load_kw[j] = st.load_kw;
    plan.net_kw[j] = st.net_kw;
    s = st.next;
  }
  return plan;
}

}  // namespace

HousePlan safePlan(const HouseParams& p, const HouseState& s0, const HorizonInputs& in) {
  return simulatePlan(p, s0, in, [&](int j0, const HouseState& s) { return safeCommand(p, s, in, j0); });
}

HousePlan replayPlan(const HouseParams& p, const HouseState& s0, const HorizonInputs& in, const HousePlan& plan) {
  return simulatePlan(p, s0, in, [&](int j0, const HouseState&) {
    const auto j = static_cast<std::size_t>(std::min(j0, plan.size() - 1));
    HouseCommand c;
    c.hvac_setpoint_c = plan.hvac_setpoint_c.at(j);
    c.hvac_heat_kw = plan.hvac_heat_kw.at(j);
    c.battery_kw = plan.battery_charge_kw.at(j) - plan.battery_discharge_kw.at(j);
    c.pv_factor = plan.pv_factor.at(j);
    c.load_factor = plan.load_factor.at(j);
    return c;
  });
}

HousePlan shiftPlan(const HousePlan& plan) {
  HousePlan out = plan;
  const int n = plan.size();
  if (n < 2) return out;
  auto shift = [](auto& v) {
    std::rotate(v.begin(), v.begin() + 1, v.end());
    v.back() = v[v.size() - 2];
  };
  shift(out.wall_temp_c);
  for (auto* v : {&out.room_temp_c, &out.hvac_setpoint_c, &out.hvac_heat_kw, &out.hvac_kw, &out.battery_charge_kw,
                  &out.battery_discharge_kw, &out.battery_energy_kwh, &out.pv_factor, &out.load_factor, &out.pv_kw,
                  &out.load_kw, &out.net_kw}) {
    shift(*v);
  }
  return out;
}

}  // namespace gei::house
