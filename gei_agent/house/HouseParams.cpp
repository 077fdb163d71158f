#include "gei_agent/house/HouseParams.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/core/Error.h"

namespace gei::house {
namespace {

// splitmix64: a well-mixed, portable 64-bit hash/step.
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Own uniform draws: 53 high bits -> [0,1), so results match on every platform.
class Draw {
 public:
  Draw(std::uint64_t seed, int house_id) {
    state_ = seed ^ (0xD1B54A32D192ED03ULL * (static_cast<std::uint64_t>(house_id) + 1));
    splitmix64(state_);
  }
  double in(double lo, double hi) {
    const double u = static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }

 private:
  std::uint64_t state_;
};

struct Scalar {
  const char* name;
  double HouseParams::*member;
  double lo, hi;  // physically sensible range, checked by validateHouseParams
};

// One table: names for the JSON file and the validation ranges live in one place.
const std::vector<Scalar>& scalars() {
  static const std::vector<Scalar> table = {
      {"pv_rated_kw", &HouseParams::pv_rated_kw, 0.0, 20.0},
      {"pv_derate_frac", &HouseParams::pv_derate_frac, 0.5, 1.0},
      {"load_peak_kw", &HouseParams::load_peak_kw, 0.1, 30.0},
      {"power_factor", &HouseParams::power_factor, 0.8, 1.0},
      {"room_heat_capacity_kwh_per_k", &HouseParams::room_heat_capacity_kwh_per_k, 0.1, 20.0},
      {"window_resistance_k_per_kw", &HouseParams::window_resistance_k_per_kw, 1.0, 200.0},
      {"wall_solar_area_m2", &HouseParams::wall_solar_area_m2, 0.0, 200.0},
      {"window_solar_area_m2", &HouseParams::window_solar_area_m2, 0.0, 100.0},
      {"window_solar_weight", &HouseParams::window_solar_weight, 0.0, 1.0},
      {"internal_gain_kw", &HouseParams::internal_gain_kw, 0.0, 3.0},
      {"hvac_rated_kw", &HouseParams::hvac_rated_kw, 0.5, 15.0},
      {"hvac_rated_heat_kw", &HouseParams::hvac_rated_heat_kw, 0.5, 60.0},
      {"hvac_setpoint_min_c", &HouseParams::hvac_setpoint_min_c, 5.0, 20.0},
      {"hvac_setpoint_max_c", &HouseParams::hvac_setpoint_max_c, 5.0, 20.0},
      {"comfort_min_c", &HouseParams::comfort_min_c, 16.0, 28.0},
      {"comfort_max_c", &HouseParams::comfort_max_c, 18.0, 30.0},
      {"battery_capacity_kwh", &HouseParams::battery_capacity_kwh, 1.0, 100.0},
      {"battery_initial_soc_frac", &HouseParams::battery_initial_soc_frac, 0.0, 1.0},
      {"battery_soc_min_frac", &HouseParams::battery_soc_min_frac, 0.0, 0.5},
      {"battery_soc_max_frac", &HouseParams::battery_soc_max_frac, 0.5, 1.0},
      {"battery_charge_max_kw", &HouseParams::battery_charge_max_kw, 0.1, 50.0},
      {"battery_discharge_max_kw", &HouseParams::battery_discharge_max_kw, 0.1, 50.0},
      {"battery_charge_eff", &HouseParams::battery_charge_eff, 0.5, 1.0},
      {"battery_discharge_eff", &HouseParams::battery_discharge_eff, 0.5, 1.0},
      {"battery_ramp_kw_per_step", &HouseParams::battery_ramp_kw_per_step, 0.01, 100.0},
      {"initial_room_temp_c", &HouseParams::initial_room_temp_c, 10.0, 40.0},
      {"initial_wall_temp_c", &HouseParams::initial_wall_temp_c, 0.0, 60.0},
  };
  return table;
}

struct Quad {
  const char* name;
  std::array<double, 4> HouseParams::*member;
  double lo, hi;
};

const std::vector<Quad>& quads() {
  static const std::vector<Quad> table = {
      {"wall_heat_capacity_kwh_per_k", &HouseParams::wall_heat_capacity_kwh_per_k, 0.1, 50.0},
      {"wall_resistance_k_per_kw", &HouseParams::wall_resistance_k_per_kw, 1.0, 200.0},
      {"wall_solar_weight", &HouseParams::wall_solar_weight, 0.0, 1.0},
  };
  return table;
}

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void require(bool ok, const std::string& what, const std::string& field, const std::string& expected,
             double got) {
  if (!ok) {
    throw InputError(what + ": house parameter '" + field + "' = " + num(got) + ", expected " + expected);
  }
}

}  // namespace

double hvacModelCop(const HouseParams& p) {
  const double lift_k = p.comfort_max_c - p.hvac_setpoint_min_c;
  return lift_k * p.hvac_rated_heat_kw / (p.hvac_rated_kw * (273.0 + p.comfort_max_c));
}

HouseParams drawHouseParams(std::uint64_t seed, int house_id) {
  Draw d(seed, house_id);
  HouseParams p;
  p.house_id = house_id;
  // The paper's ranges.
  p.pv_rated_kw = d.in(5.0, 7.0);
  p.hvac_rated_kw = d.in(3.0, 5.0);
  p.battery_capacity_kwh = d.in(15.0, 20.0);
  p.battery_initial_soc_frac = d.in(0.40, 0.50);
  p.load_peak_kw = d.in(10.0, 15.0);
  // Our choices (GridLAB-D-like magnitudes), spread +-20 % so houses differ.
  p.hvac_rated_heat_kw = 3.0 * p.hvac_rated_kw;
  p.battery_charge_max_kw = p.battery_capacity_kwh / 3.5;  // ~0.29 C: 4.3-5.7 kW
  p.battery_discharge_max_kw = p.battery_charge_max_kw;
  p.battery_ramp_kw_per_step = 0.6 * p.battery_charge_max_kw;
  p.room_heat_capacity_kwh_per_k = d.in(1.2, 1.8);
  for (int i = 0; i < 4; ++i) {
    p.wall_heat_capacity_kwh_per_k[static_cast<std::size_t>(i)] = d.in(2.0, 3.0);
    p.wall_resistance_k_per_kw[static_cast<std::size_t>(i)] = d.in(8.0, 12.0);
  }
  p.window_resistance_k_per_kw = d.in(13.0, 19.0);
  p.internal_gain_kw = d.in(0.3, 0.5);
  p.comfort_max_c = d.in(25.0, 26.0);
  p.comfort_min_c = p.comfort_max_c - 3.5;
  p.initial_room_temp_c = p.comfort_max_c - d.in(1.0, 2.0);
  p.initial_wall_temp_c = d.in(26.0, 28.0);
  return p;
}

void validateHouseParams(const HouseParams& p, const std::string& what) {
  for (const Scalar& s : scalars()) {
    const double v = p.*(s.member);
    require(std::isfinite(v) && v >= s.lo && v <= s.hi, what, s.name,
            "in [" + num(s.lo) + ", " + num(s.hi) + "]", v);
  }
  for (const Quad& q : quads()) {
    for (std::size_t i = 0; i < 4; ++i) {
      const double v = (p.*(q.member))[i];
      require(std::isfinite(v) && v >= q.lo && v <= q.hi, what,
              std::string(q.name) + "[" + std::to_string(i) + "]",
              "in [" + num(q.lo) + ", " + num(q.hi) + "]", v);
    }
  }
  require(p.hvac_setpoint_max_c > p.hvac_setpoint_min_c, what, "hvac_setpoint_max_c",
          "> hvac_setpoint_min_c", p.hvac_setpoint_max_c);
  require(p.comfort_max_c >= p.comfort_min_c + 1.0, what, "comfort_max_c", "at least comfort_min_c + 1",
          p.comfort_max_c);
  // Cooling-only HVAC: the supply air must stay colder than any allowed room temperature,
  // otherwise P_hvac could turn negative in the paper's formula.
  require(p.hvac_setpoint_max_c < p.comfort_min_c - 1.0, what, "hvac_setpoint_max_c",
          "below comfort_min_c - 1 (cooling supply air colder than the room)", p.hvac_setpoint_max_c);
  require(p.battery_soc_max_frac > p.battery_soc_min_frac + 0.1, what, "battery_soc_max_frac",
          "at least battery_soc_min_frac + 0.1", p.battery_soc_max_frac);
  require(p.battery_initial_soc_frac >= p.battery_soc_min_frac &&
              p.battery_initial_soc_frac <= p.battery_soc_max_frac,
          what, "battery_initial_soc_frac", "within [battery_soc_min_frac, battery_soc_max_frac]",
          p.battery_initial_soc_frac);
  require(p.initial_room_temp_c >= p.comfort_min_c && p.initial_room_temp_c <= p.comfort_max_c, what,
          "initial_room_temp_c", "within the comfort band", p.initial_room_temp_c);
}

HouseParams loadHouseParams(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open house parameter file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw InputError(path + ": expected a JSON object of house parameters");
  HouseParams p;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    bool known = false;
    if (key == "house_id") {
      if (!it->is_number_integer()) throw InputError(path + ": field 'house_id': expected an integer");
      p.house_id = it->get<int>();
      known = true;
    }
    for (const Scalar& s : scalars()) {
      if (key != s.name) continue;
      if (!it->is_number()) throw InputError(path + ": field '" + key + "': expected a number");
      p.*(s.member) = it->get<double>();
      known = true;
    }
    for (const Quad& q : quads()) {
      if (key != q.name) continue;
      if (!it->is_array() || it->size() != 4) {
        throw InputError(path + ": field '" + key + "': expected an array of 4 numbers");
      }
      for (std::size_t i = 0; i < 4; ++i) {
        if (!(*it)[i].is_number()) throw InputError(path + ": field '" + key + "': expected numbers");
        (p.*(q.member))[i] = (*it)[i].get<double>();
      }
      known = true;
    }
    if (!known) throw InputError(path + ": unknown field '" + key + "'");
  }
  validateHouseParams(p, path);
  return p;
}

void saveHouseParams(const HouseParams& p, const std::string& path) {
  nlohmann::json j;
  j["house_id"] = p.house_id;
  for (const Scalar& s : scalars()) j[s.name] = p.*(s.member);
  for (const Quad& q : quads()) j[q.name] = p.*(q.member);
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write house parameter file");
  out << j.dump(2) << "\n";
}

}  // namespace gei::house
