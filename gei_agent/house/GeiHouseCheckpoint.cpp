// A GEI house's checkpoint: what its next step reads besides the forecast. Restored, the
// house solves the next step from the very same points as if it had never stopped.
#include <string>

#include "common/core/Error.h"
#include "gei_agent/house/GeiHouse.h"

namespace gei::house {
namespace {
using io::CheckpointReader;
using io::CheckpointWriter;

void putPlan(CheckpointWriter& w, const std::string& key, const HousePlan& p) {
  std::vector<double> walls;
  for (const auto& a : p.wall_temp_c) walls.insert(walls.end(), a.begin(), a.end());
  w.put(key + ".wall_temp_c", walls);
  w.put(key + ".room_temp_c", p.room_temp_c);
  w.put(key + ".hvac_setpoint_c", p.hvac_setpoint_c);
  w.put(key + ".hvac_heat_kw", p.hvac_heat_kw);
  w.put(key + ".hvac_kw", p.hvac_kw);
  w.put(key + ".battery_charge_kw", p.battery_charge_kw);
  w.put(key + ".battery_discharge_kw", p.battery_discharge_kw);
  w.put(key + ".battery_energy_kwh", p.battery_energy_kwh);
  w.put(key + ".pv_factor", p.pv_factor);
  w.put(key + ".load_factor", p.load_factor);
  w.put(key + ".pv_kw", p.pv_kw);
  w.put(key + ".load_kw", p.load_kw);
  w.put(key + ".net_kw", p.net_kw);
}

HousePlan getPlan(const CheckpointReader& r, const std::string& key) {
  HousePlan p;
  const auto walls = r.numbers(key + ".wall_temp_c");
  if (walls.size() % 4 != 0) throw InputError(r.origin() + ": " + key + ".wall_temp_c is not 4 values per interval");
  for (size_t i = 0; i < walls.size(); i += 4) p.wall_temp_c.push_back({walls[i], walls[i + 1], walls[i + 2], walls[i + 3]});
  p.room_temp_c = r.numbers(key + ".room_temp_c");
  p.hvac_setpoint_c = r.numbers(key + ".hvac_setpoint_c");
  p.hvac_heat_kw = r.numbers(key + ".hvac_heat_kw");
  p.hvac_kw = r.numbers(key + ".hvac_kw");
  p.battery_charge_kw = r.numbers(key + ".battery_charge_kw");
  p.battery_discharge_kw = r.numbers(key + ".battery_discharge_kw");
  p.battery_energy_kwh = r.numbers(key + ".battery_energy_kwh");
  p.pv_factor = r.numbers(key + ".pv_factor");
  p.load_factor = r.numbers(key + ".load_factor");
  p.pv_kw = r.numbers(key + ".pv_kw");
  p.load_kw = r.numbers(key + ".load_kw");
  p.net_kw = r.numbers(key + ".net_kw");
  // Every trajectory of a plan has one value per interval (shiftPlan and replayPlan index them so).
  const std::size_t n = p.net_kw.size();
  for (const auto* v : {&p.room_temp_c, &p.hvac_setpoint_c, &p.hvac_heat_kw, &p.hvac_kw, &p.battery_charge_kw,
                        &p.battery_discharge_kw, &p.battery_energy_kwh, &p.pv_factor, &p.load_factor, &p.pv_kw,
                        &p.load_kw})
    if (v->size() != n)
      throw InputError(r.origin() + ": " + key + " has trajectories of different lengths (expected " +
                       std::to_string(n) + " values each, as net_kw)");
  if (p.wall_temp_c.size() != n)
    throw InputError(r.origin() + ": " + key + ".wall_temp_c has " + std::to_string(p.wall_temp_c.size()) +
                     " intervals, expected " + std::to_string(n) + " (as net_kw)");
  return p;
}

void putPoint(CheckpointWriter& w, const std::string& key, const NlpPoint& p) {
  w.put(key + ".x", p.x);
  w.put(key + ".z_lo", p.z_lo);
  w.put(key + ".z_hi", p.z_hi);
  w.put(key + ".lambda", p.lambda);
}

NlpPoint getPoint(const CheckpointReader& r, const std::string& key) {
  return {r.numbers(key + ".x"), r.numbers(key + ".z_lo"), r.numbers(key + ".z_hi"), r.numbers(key + ".lambda")};
}

template <typename E>
E getEnum(const CheckpointReader& r, const std::string& key, int count) {
  const long long v = r.integer(key);
  if (v < 0 || v >= count) throw InputError(r.origin() + ": " + key + " = " + std::to_string(v) + " is out of range");
  return static_cast<E>(v);
}
}  // namespace

void GeiHouse::saveCheckpoint(CheckpointWriter& w) const {
  w.put("house.id", p_.house_id);
  w.put("house.seed", static_cast<long long>(seed_));
  const std::vector<double> walls(state_.wall_temp_c.begin(), state_.wall_temp_c.end());
  w.put("state.wall_temp_c", walls);
  w.put("state.room_temp_c", state_.room_temp_c);
  w.put("state.battery_energy_kwh", state_.battery_energy_kwh);
  w.put("state.battery_charge_kw", state_.battery_charge_kw);
  w.put("state.battery_discharge_kw", state_.battery_discharge_kw);
  w.put("range.have", have_range_);
  w.put("range.t_k", static_cast<long long>(last_range_.t_k));
  w.put("range.lower_kw", last_range_.lower_kw);
  w.put("range.upper_kw", last_range_.upper_kw);
  w.put("range.source", static_cast<int>(last_range_.source));
  w.put("range.lower_status", static_cast<int>(last_range_.lower_status));
  w.put("range.upper_status", static_cast<int>(last_range_.upper_status));
  putPlan(w, "range.lower_plan", last_range_.lower_plan);
  putPlan(w, "range.upper_plan", last_range_.upper_plan);
  w.put("op.have", have_op_plan_);
  putPlan(w, "op.plan", last_op_plan_);
  putPoint(w, "warm.upper", warm_upper_);
  putPoint(w, "warm.op", warm_op_);
}

void GeiHouse::restoreCheckpoint(const CheckpointReader& r) {
  if (r.integer("house.id") != p_.house_id || r.integer("house.seed") != static_cast<long long>(seed_))
    throw InputError(r.origin() + ": the checkpoint of house " + std::to_string(r.integer("house.id")) + " seed " +
                     std::to_string(r.integer("house.seed")) + ", expected house " + std::to_string(p_.house_id) +
                     " seed " + std::to_string(seed_));
  HouseState st;
  const auto walls = r.numbers("state.wall_temp_c");
  if (walls.size() != st.wall_temp_c.size()) throw InputError(r.origin() + ": state.wall_temp_c needs 4 values");
  std::copy(walls.begin(), walls.end(), st.wall_temp_c.begin());
  st.room_temp_c = r.number("state.room_temp_c");
  st.battery_energy_kwh = r.number("state.battery_energy_kwh");
  st.battery_charge_kw = r.number("state.battery_charge_kw");
  st.battery_discharge_kw = r.number("state.battery_discharge_kw");
  FlexRange range;
  range.t_k = r.integer("range.t_k");
  range.lower_kw = r.numbers("range.lower_kw");
  range.upper_kw = r.numbers("range.upper_kw");
  range.source = getEnum<RangeSource>(r, "range.source", 3);
  range.lower_status = getEnum<NlpStatus>(r, "range.lower_status", 5);
  range.upper_status = getEnum<NlpStatus>(r, "range.upper_status", 5);
  range.lower_plan = getPlan(r, "range.lower_plan");
  range.upper_plan = getPlan(r, "range.upper_plan");
  // Everything read before anything changes: a bad file leaves the house as it was.
  HousePlan op = getPlan(r, "op.plan");
  NlpPoint warm_upper = getPoint(r, "warm.upper"), warm_op = getPoint(r, "warm.op");
  const bool have_range = r.flag("range.have"), have_op = r.flag("op.have");
  state_ = st;
  have_range_ = have_range;
  last_range_ = std::move(range);
  have_op_plan_ = have_op;
  last_op_plan_ = std::move(op);
  warm_upper_ = std::move(warm_upper);
  warm_op_ = std::move(warm_op);
}

}  // namespace gei::house
