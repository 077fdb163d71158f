#include "gei_agent/house/Forecast.h"

#include <algorithm>
#include <cmath>

namespace gei::house {
namespace {
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
}  // namespace

double forecastErrorFrac(std::uint64_t seed, int house_id, SimSeconds t_s, int channel, double amplitude) {
  // Errors are per 15-minute interval: all times in one interval share the error.
  const auto q = static_cast<std::uint64_t>(t_s / DayProfiles::kSampleDt_s);
  std::uint64_t h = mix(seed + 0x9E3779B97F4A7C15ULL);
  h = mix(h ^ (static_cast<std::uint64_t>(house_id) * 0xD1B54A32D192ED03ULL));
  h = mix(h ^ (q * 0x8CB92BA72F3D8DD7ULL));
  h = mix(h ^ (static_cast<std::uint64_t>(channel) + 0x632BE59BD9B4E019ULL));
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;  // [0, 1)
  return amplitude * (2.0 * u - 1.0);
}

double loadKw(const HouseParams& p, const DayProfiles& d, SimSeconds t_s, bool forecast, std::uint64_t seed,
              const ForecastErrorSpec& err) {
  const double f = p.load_peak_kw * d.loadPu(t_s);
  if (forecast) return f;
  return f * (1.0 + forecastErrorFrac(seed, p.house_id, t_s, 0, err.load_frac));
}

double pvKw(const HouseParams& p, const DayProfiles& d, SimSeconds t_s, bool forecast, std::uint64_t seed,
            const ForecastErrorSpec& err) {
  // PVWatts-style: nameplate x GHI / 1 kW/m2 x derate (no tilt model; GHI stands in for POA).
  const double f = p.pv_rated_kw * p.pv_derate_frac * d.ghiWm2(t_s) / 1000.0;
  if (forecast) return f;
  return f * (1.0 + forecastErrorFrac(seed, p.house_id, t_s, 1, err.pv_frac));
}

double passiveLoadKw(const HouseParams& p, const DayProfiles& d, SimSeconds t_s, bool forecast,
                     std::uint64_t seed, const ForecastErrorSpec& err) {
  return loadKw(p, d, t_s, forecast, seed, err);
}

double reactiveKvar(const HouseParams& p, double load_kw, double hvac_kw) {
  const double tan_phi = std::tan(std::acos(p.power_factor));
  return tan_phi * (load_kw + hvac_kw);
}

double geiMeterReactiveKvar(const HouseParams& p, double load_kw, double hvac_kw, double pv_kw, double battery_kw) {
  const double q_load = reactiveKvar(p, load_kw, hvac_kw);
  auto headroom = [](double s_kva, double p_kw) { return std::sqrt(std::max(0.0, s_kva * s_kva - p_kw * p_kw)); };
  const double max_battery_kw = std::max(p.battery_charge_max_kw, p.battery_discharge_max_kw);
  const double q_headroom = headroom(p.pv_rated_kw, pv_kw) + headroom(max_battery_kw, battery_kw);
  const double q_inverters = std::clamp(q_load, -q_headroom, q_headroom);
  return q_load - q_inverters;
}

}  // namespace gei::house
