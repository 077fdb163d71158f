// Parameters, scenario-day data and forecasts: the inputs every house model rests on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "common/core/Error.h"
#include "common/profiles/DayProfiles.h"
#include "gei_agent/house/Forecast.h"
#include "gei_agent/house/HouseParams.h"

using namespace gei::house;

TEST(house_params, DrawIsDeterministicAndWithinPaperRanges) {
  for (int id = 1; id <= 120; ++id) {
    const HouseParams a = drawHouseParams(7, id);
    const HouseParams b = drawHouseParams(7, id);
    EXPECT_EQ(a.pv_rated_kw, b.pv_rated_kw);
    EXPECT_EQ(a.battery_capacity_kwh, b.battery_capacity_kwh);
    EXPECT_GE(a.pv_rated_kw, 5.0);
    EXPECT_LE(a.pv_rated_kw, 7.0);
    EXPECT_GE(a.hvac_rated_kw, 3.0);
    EXPECT_LE(a.hvac_rated_kw, 5.0);
    EXPECT_GE(a.battery_capacity_kwh, 15.0);
    EXPECT_LE(a.battery_capacity_kwh, 20.0);
    EXPECT_GE(a.battery_initial_soc_frac, 0.40);
    EXPECT_LE(a.battery_initial_soc_frac, 0.50);
    EXPECT_GE(a.load_peak_kw, 10.0);
    EXPECT_LE(a.load_peak_kw, 15.0);
    EXPECT_NO_THROW(validateHouseParams(a, "draw"));
    // The model COP makes the largest lift at rated heat flow draw the rated power.
    const double lift = a.comfort_max_c - a.hvac_setpoint_min_c;
    const double p_kw = lift * a.hvac_rated_heat_kw / (hvacModelCop(a) * (273.0 + a.comfort_max_c));
    EXPECT_NEAR(p_kw, a.hvac_rated_kw, 1e-9);
  }
  EXPECT_NE(drawHouseParams(7, 1).pv_rated_kw, drawHouseParams(7, 2).pv_rated_kw);
  EXPECT_NE(drawHouseParams(7, 1).pv_rated_kw, drawHouseParams(8, 1).pv_rated_kw);
}

TEST(house_params, BadParametersRejectedWithFieldName) {
  HouseParams p = drawHouseParams(1, 3);
  p.battery_charge_eff = 1.2;
  try {
    validateHouseParams(p, "house 3");
    FAIL() << "expected InputError";
  } catch (const gei::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("battery_charge_eff"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("house 3"), std::string::npos) << e.what();
  }
  p = drawHouseParams(1, 3);
  p.wall_resistance_k_per_kw[2] = -1.0;
  EXPECT_THROW(validateHouseParams(p, "x"), gei::InputError);
  p = drawHouseParams(1, 3);
  p.hvac_setpoint_max_c = p.comfort_min_c;  // supply air as warm as the room
  EXPECT_THROW(validateHouseParams(p, "x"), gei::InputError);
  p = drawHouseParams(1, 3);
  p.room_heat_capacity_kwh_per_k = std::nan("");
  EXPECT_THROW(validateHouseParams(p, "x"), gei::InputError);
}

TEST(house_params, JsonRoundTripAndUnknownKey) {
  const HouseParams p = drawHouseParams(42, 17);
  const std::string path = "/tmp/house_params_test_17.json";
  saveHouseParams(p, path);
  const HouseParams q = loadHouseParams(path);
  EXPECT_EQ(q.house_id, 17);
  EXPECT_DOUBLE_EQ(q.pv_rated_kw, p.pv_rated_kw);
  EXPECT_DOUBLE_EQ(q.wall_resistance_k_per_kw[3], p.wall_resistance_k_per_kw[3]);
  {
    std::ofstream out(path);
    out << R"({"house_id": 1, "pv_rated_kw": 6, "pv_ratd_kw": 5})";
  }
  try {
    loadHouseParams(path);
    FAIL();
  } catch (const gei::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pv_ratd_kw"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(house_profiles, ScenarioDayLoadsAndIsAHotJulyDay) {
  const DayProfiles d = loadDayProfiles("data");
  ASSERT_EQ(d.temp_out_c.size(), 96u);
  EXPECT_NEAR(d.tempOutC(9 * 3600), 32.9, 0.2);  // TMY3 07/27 09:00 reading 32.8, 10:00 33.9
  EXPECT_GT(d.tempOutC(13 * 3600), 36.0);
  EXPECT_EQ(d.ghiWm2(2 * 3600), 0.0);
  EXPECT_GT(d.ghiWm2(12 * 3600), 900.0);
  double mx = 0.0;
  for (double v : d.load_pu) mx = std::max(mx, v);
  EXPECT_DOUBLE_EQ(mx, 1.0);
  // Wrap past midnight.
  EXPECT_EQ(d.loadPu(24 * 3600 + 900), d.loadPu(900));
}

TEST(house_profiles, BadFileNamesLine) {
  const std::string path = "/tmp/house_bad_weather.csv";
  {
    std::ofstream out(path);
    out << "time_hhmm,temp_out_c,ghi_w_m2\n00:00,20,0\n00:15,abc,0\n";
  }
  try {
    loadDayProfiles(path, "data/profiles/residential_load.csv");
    FAIL();
  } catch (const gei::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("temp_out_c"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadDayProfiles("/nonexistent"), gei::InputError);
  std::remove(path.c_str());
}

TEST(house_forecast, ActualDiffersFromForecastDeterministically) {
  const DayProfiles d = loadDayProfiles("data");
  const HouseParams p = drawHouseParams(5, 11);
  int differ = 0;
  double max_err = 0.0;
  for (gei::SimSeconds t = 9 * 3600; t < 13 * 3600; t += 900) {
    const double f = loadKw(p, d, t, true, 5);
    const double a = loadKw(p, d, t, false, 5);
    EXPECT_EQ(a, loadKw(p, d, t, false, 5));
    EXPECT_NEAR(f, p.load_peak_kw * d.loadPu(t), 1e-12);
    max_err = std::max(max_err, std::abs(a / f - 1.0));
    if (std::abs(a - f) > 1e-6) ++differ;
    const double pv_f = pvKw(p, d, t, true, 5);
    const double pv_a = pvKw(p, d, t, false, 5);
    EXPECT_LE(std::abs(pv_a / pv_f - 1.0), 0.05 + 1e-12);
    EXPECT_EQ(passiveLoadKw(p, d, t, false, 5), a);
  }
  EXPECT_GE(differ, 14);
  EXPECT_LE(max_err, 0.05 + 1e-12);
  EXPECT_GT(max_err, 0.01);
  EXPECT_NE(loadKw(p, d, 36000, false, 5), loadKw(p, d, 36000, false, 6));
  EXPECT_NEAR(reactiveKvar(p, 1.0, 0.0), std::tan(std::acos(0.95)), 1e-12);
}

TEST(HouseData, GeiMeterHoldsUnityPowerFactorWithinInverterHeadroom) {
  HouseParams p;  // PV 6 kW, battery 5 kW, pf 0.95
  // The inverters supply the load's reactive power: the meter shows none.
  EXPECT_NEAR(geiMeterReactiveKvar(p, 3.0, 1.0, 2.0, 0.5), 0.0, 1e-12);
  EXPECT_NEAR(geiMeterReactiveKvar(p, 1.0, 0.0, 4.0, 0.0), 0.0, 1e-12);
  // Inverters at their kVA (PV 6 of 6 kW, battery 5 of 5 kW): no headroom, the load's q shows.
  EXPECT_NEAR(geiMeterReactiveKvar(p, 12.0, 3.0, 6.0, -5.0), reactiveKvar(p, 12.0, 3.0),
              1e-12);
  // Partly limited: the inverters give exactly their headroom.
  const double q = geiMeterReactiveKvar(p, 12.0, 3.0, 5.9, -5.0);
  EXPECT_NEAR(reactiveKvar(p, 12.0, 3.0) - q, std::sqrt(36.0 - 5.9 * 5.9), 1e-9);
}
