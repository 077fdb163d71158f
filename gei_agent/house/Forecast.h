#pragma once
// What the house expects (forecast) and what then happens (actual) for its load and PV.
// Forecast = the day profile scaled by the house's size; actual = forecast x (1 + e) with
// e a seeded error, deterministic from (seed, house_id, time, channel), so tracking is
// tested against a world that does not follow the plan exactly. Weather is taken as
// forecast perfectly (the TMY3 day is both).
#include <cstdint>

#include "common/core/SimTime.h"
#include "common/profiles/DayProfiles.h"
#include "gei_agent/house/HouseParams.h"

namespace gei::house {

// The day's weather and load shape are shared with grid_sim and the utility (common/profiles).
using profiles::DayProfiles;
using profiles::loadDayProfiles;

struct ForecastErrorSpec {
  double load_frac = 0.05;  // actual load within +-5 % of forecast (uniform)
  double pv_frac = 0.05;    // actual PV within +-5 % of forecast (uniform)
};

// Seeded error in [-amplitude, amplitude]; channel 0 = load, 1 = PV.
double forecastErrorFrac(std::uint64_t seed, int house_id, SimSeconds t_s, int channel, double amplitude);

// Non-HVAC load of the interval containing t, kW (the paper's P~load when forecast).
double loadKw(const HouseParams& p, const DayProfiles& d, SimSeconds t_s, bool forecast, std::uint64_t seed,
              const ForecastErrorSpec& err = {});
// Available PV of the interval containing t, kW AC (the paper's P~PV when forecast).
double pvKw(const HouseParams& p, const DayProfiles& d, SimSeconds t_s, bool forecast, std::uint64_t seed,
            const ForecastErrorSpec& err = {});

// The passive house (no GEI) is a plain load: its meter reading is its actual load, its
// range the degenerate [forecast, forecast].
double passiveLoadKw(const HouseParams& p, const DayProfiles& d, SimSeconds t_s, bool forecast,
                     std::uint64_t seed, const ForecastErrorSpec& err = {});

// Reactive power of the load and the HVAC: they draw at the house's
// power factor (0.95 lagging by default, Q > 0 consumed); a passive house's meter shows
// q_kvar = tan(acos(pf)) * (P_load + P_hvac).
double reactiveKvar(const HouseParams& p, double load_kw, double hvac_kw);

// A GEI house's meter: its PV and battery inverters (each rated at its device's kW, in
// kVA) supply the load's reactive power so that the meter shows unity power factor (what
// the utility plans with), as far as the headroom left beside their active power allows;
// the rest shows at the meter. Without this, a house whose PV and battery cover its active
// load would still draw its load's full reactive power from the grid-forming sources,
// whose few kVA then go to reactive power the utility cannot see (measured: 48 kvar of
// the two GFMs' 49 kVA at 100 % GEI).
double geiMeterReactiveKvar(const HouseParams& p, double load_kw, double hvac_kw, double pv_kw, double battery_kw);

}  // namespace gei::house
