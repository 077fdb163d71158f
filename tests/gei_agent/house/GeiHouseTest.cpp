// The three Ipopt problems through GeiHouse: range consistency, every limit in every
// returned solution, dispatch tracking, standalone operation, bad input and fallbacks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "common/core/Error.h"
#include "gei_agent/house/GeiHouse.h"
#include "gei_agent/house/HousePlant.h"

using namespace gei::house;

namespace {

const DayProfiles& day() {
  static const DayProfiles d = loadDayProfiles("data");
  return d;
}

// Every device limit and model equation that a returned plan must satisfy.
void expectPlanWithinLimits(const HouseParams& p, const HouseState& s0, const HousePlan& plan, const std::string& what) {
  const double tol = 1e-5;
  const double cop = hvacModelCop(p);
  double prev_c = s0.battery_charge_kw, prev_d = s0.battery_discharge_kw;
  for (int j = 0; j < plan.size(); ++j) {
    const auto s = static_cast<std::size_t>(j);
    const std::string at = what + " k=" + std::to_string(j + 1);
    EXPECT_GE(plan.room_temp_c[s], p.comfort_min_c - tol) << at;
    EXPECT_LE(plan.room_temp_c[s], p.comfort_max_c + tol) << at;
    EXPECT_GE(plan.hvac_setpoint_c[s], p.hvac_setpoint_min_c - tol) << at;
    EXPECT_LE(plan.hvac_setpoint_c[s], p.hvac_setpoint_max_c + tol) << at;
    EXPECT_GE(plan.hvac_heat_kw[s], -p.hvac_rated_heat_kw - tol) << at;
    EXPECT_LE(plan.hvac_heat_kw[s], tol) << at;
    EXPECT_GE(plan.hvac_kw[s], -tol) << at;
    EXPECT_LE(plan.hvac_kw[s], p.hvac_rated_kw + tol) << at;
    const double tr = plan.room_temp_c[s];
    EXPECT_NEAR(plan.hvac_kw[s], (plan.hvac_setpoint_c[s] - tr) * plan.hvac_heat_kw[s] / (cop * (273.0 + tr)), 1e-5)
        << at << " power of HVAC";
    const double c = plan.battery_charge_kw[s], d = plan.battery_discharge_kw[s];
    EXPECT_GE(c, 0.0) << at;
    EXPECT_GE(d, 0.0) << at;
    EXPECT_FALSE(c > 1e-3 && d > 1e-3) << at << " charges " << c << " and discharges " << d;
    EXPECT_LE(c, p.battery_charge_max_kw + tol) << at;
    EXPECT_LE(d, p.battery_discharge_max_kw + tol) << at;
    EXPECT_LE(std::abs(c - prev_c), p.battery_ramp_kw_per_step + 1e-3) << at << " charge ramp";
    EXPECT_LE(std::abs(d - prev_d), p.battery_ramp_kw_per_step + 1e-3) << at << " discharge ramp";
    prev_c = c;
    prev_d = d;
    EXPECT_GE(plan.battery_energy_kwh[s], p.battery_soc_min_frac * p.battery_capacity_kwh - tol) << at;
    EXPECT_LE(plan.battery_energy_kwh[s], p.battery_soc_max_frac * p.battery_capacity_kwh + tol) << at;
    EXPECT_GE(plan.pv_factor[s], 0.5 - tol) << at;
    EXPECT_LE(plan.pv_factor[s], 1.0 + tol) << at;
    EXPECT_GE(plan.load_factor[s], 0.5 - tol) << at;
    EXPECT_LE(plan.load_factor[s], 1.0 + tol) << at;
    EXPECT_NEAR(plan.net_kw[s], c - d - plan.pv_kw[s] + plan.load_kw[s] + plan.hvac_kw[s], 1e-5) << at << " lGEI POWER";
  }
}

}  // namespace

TEST(house_range, LowerBelowUpperAndEveryLimitHolds) {
  int solved = 0;
  for (int id : {1, 38, 52, 76, 111}) {
    GeiHouse h(drawHouseParams(11, id), day(), 11);
    for (gei::SimSeconds t = 9 * 3600; t < 13 * 3600; t += 3600) {
      const HouseState s0 = h.state();
      const FlexRange r = h.estimateRange(t);
      ASSERT_EQ(r.lower_kw.size(), 12u);
      ASSERT_EQ(r.upper_kw.size(), 12u);
      for (std::size_t j = 0; j < 12; ++j) {
        ASSERT_TRUE(std::isfinite(r.lower_kw[j]) && std::isfinite(r.upper_kw[j]));
        EXPECT_LE(r.lower_kw[j], r.upper_kw[j]) << "house " << id << " k=" << j + 1;
      }
      if (r.source == RangeSource::kSolved) {
        ++solved;
        const std::string what = "house " + std::to_string(id) + " " + gei::formatClock(t);
        expectPlanWithinLimits(h.params(), s0, r.upper_plan, what + " upper");
        expectPlanWithinLimits(h.params(), s0, r.lower_plan, what + " lower");
        // The sums are the optima: upper's sum >= lower's sum by a real margin.
        double su = 0, sl = 0;
        for (std::size_t j = 0; j < 12; ++j) su += r.upper_kw[j], sl += r.lower_kw[j];
        EXPECT_GT(su - sl, 12.0) << what;
      }
      h.operate(t, false, nullptr);
      // four hourly checks with 3 quarter-hour steps between them
      for (int q = 1; q < 4; ++q) {
        h.estimateRange(t + q * 900);
        h.operate(t + q * 900, false, nullptr);
      }
    }
  }
  EXPECT_EQ(solved, 20) << "every range solve should succeed on the scenario day";
}

TEST(house_track, LowerUpperAndMidpointDispatchTracked) {
  double worst_frac = 0.0;
  std::string worst_at;
  for (int id : {1, 38, 52, 76, 111}) {
    for (int which = 0; which < 3; ++which) {
      GeiHouse h(drawHouseParams(11, id), day(), 11);
      const gei::SimSeconds t = 10 * 3600;
      const HouseState s0 = h.state();
      const FlexRange r = h.estimateRange(t);
      ASSERT_EQ(r.source, RangeSource::kSolved);
      std::vector<double> ref(12);
      for (std::size_t j = 0; j < 12; ++j) {
        ref[j] = which == 0 ? r.lower_kw[j] : which == 1 ? r.upper_kw[j] : 0.5 * (r.lower_kw[j] + r.upper_kw[j]);
      }
      const MeterSample m = h.operate(t, true, &ref);
      ASSERT_EQ(m.source, OpSource::kSolved);
      EXPECT_EQ(m.log.mode, "track");
      expectPlanWithinLimits(h.params(), s0, m.plan, "track");
      // A dispatch at a bound is that bound's trajectory, exactly, with no new solve.
      if (which < 2) {
        EXPECT_EQ(m.log.iterations, r.iterations) << "house " << id << " dispatch " << which;
      }
      for (std::size_t j = 0; j < 12; ++j) {
        const double width = r.upper_kw[j] - r.lower_kw[j];
        const double frac = std::abs(m.plan.net_kw[j] - ref[j]) / width;
        if (frac > worst_frac) {
          worst_frac = frac;
          worst_at = "house " + std::to_string(id) + (which == 0 ? " lower" : which == 1 ? " upper" : " midpoint") +
                     " k=" + std::to_string(j + 1) + " width " + std::to_string(width) + " kW";
        }
        EXPECT_LT(frac, 0.01) << "house " << id << " dispatch " << which << " k=" << j + 1;
      }
    }
  }
  std::printf("worst tracking error: %.4f %% of the range width (%s)\n", 100.0 * worst_frac, worst_at.c_str());
}

// The actual load and PV differ from the forecast (+-5 %); the battery takes the
// difference, so that the meter shows the dispatch the utility planned with (a dispatch in
// the middle of the range leaves the battery room both ways).
TEST(house_track, TheBatteryHoldsTheMeterAtTheDispatchDespiteForecastError) {
  for (int id : {1, 38, 52, 76, 111}) {
    GeiHouse h(drawHouseParams(11, id), day(), 11);
    const gei::SimSeconds t = 10 * 3600;
    const FlexRange r = h.estimateRange(t);
    ASSERT_EQ(r.source, RangeSource::kSolved);
    std::vector<double> ref(12);
    for (std::size_t j = 0; j < 12; ++j) ref[j] = 0.5 * (r.lower_kw[j] + r.upper_kw[j]);
    const MeterSample m = h.operate(t, true, &ref);
    ASSERT_EQ(m.log.mode, "track");
    EXPECT_NEAR(m.p_kw, ref[0], 1e-6) << "house " << id << " (without the trim the meter is off by the forecast error)";
  }
}

// At either bound of its range (where the MPC often dispatches it) the house still holds its
// meter at the dispatch whatever its forecast error: every plan keeps that error inside the
// battery's power and ramp limits. Without the reserve, a battery planned at its discharge
// limit absorbs a load below the forecast but not one above (one-sided: it adds up over an
// island, docs/frequency.md).
TEST(house_track, AtEitherBoundOfItsRangeTheMeterHoldsTheDispatch) {
  int cases = 0;
  for (int id = 1; id <= 40; ++id) {
    for (const gei::SimSeconds t : {10 * 3600, 12 * 3600}) {
      for (int which = 0; which < 2; ++which) {
        GeiHouse h(drawHouseParams(11, id), day(), 11);
        const FlexRange r = h.estimateRange(t);
        if (r.source != RangeSource::kSolved) continue;
        std::vector<double> ref = which == 0 ? r.lower_kw : r.upper_kw;
        const MeterSample m = h.operate(t, true, &ref);
        ASSERT_EQ(m.log.mode, "track");
        EXPECT_NEAR(m.p_kw, ref[0], 1e-6) << "house " << id << " at " << t / 3600 << ":00, "
                                          << (which == 0 ? "lower" : "upper") << " bound";
        ++cases;
      }
    }
  }
  EXPECT_GE(cases, 150);
}

TEST(house_agent, StandaloneUntilEnergizedAt10ThenTracks) {
  GeiHouse h(drawHouseParams(11, 38), day(), 11);
  const std::string log_path = "/tmp/house_agent_test_log.csv";
  int steps = 0;
  for (gei::SimSeconds t = 9 * 3600; t < 13 * 3600; t += 900, ++steps) {
    const FlexRange r = h.estimateRange(t);
    ASSERT_EQ(r.source, RangeSource::kSolved) << gei::formatClock(t) << " " << r.message;
    const bool served = t >= 10 * 3600;
    std::vector<double> mid(12);
    for (std::size_t j = 0; j < 12; ++j) mid[j] = 0.5 * (r.lower_kw[j] + r.upper_kw[j]);
    const MeterSample m = h.operate(t, served, served ? &mid : nullptr);
    ASSERT_TRUE(std::isfinite(m.p_kw) && std::isfinite(m.q_kvar));
    EXPECT_GE(h.state().room_temp_c, h.params().comfort_min_c - 1e-5);
    EXPECT_LE(h.state().room_temp_c, h.params().comfort_max_c + 1e-5);
    // The meter differs from the plan only by the actual-vs-forecast error of load and PV.
    const double err_bound = 0.05 * (m.plan.load_kw[0] + m.plan.pv_kw[0]) + 1e-6;
    EXPECT_LE(std::abs(m.p_kw - m.plan.net_kw[0]), err_bound) << gei::formatClock(t);
    const double width = r.upper_kw[0] - r.lower_kw[0];
    if (!served) {
      // Standalone: minimize consumption, i.e. run AT the lower bound of its own range.
      EXPECT_EQ(m.log.mode, "min_consumption");
      EXPECT_NEAR(m.plan.net_kw[0], r.lower_kw[0], 1e-6);
      EXPECT_LT(m.p_kw - r.lower_kw[0], 0.1 * width) << "near the lower bound";
    } else {
      EXPECT_EQ(m.log.mode, "track");
      EXPECT_NEAR(m.plan.net_kw[0], mid[0], 0.01 * width);
    }
  }
  EXPECT_EQ(steps, 16);
  writeHouseLogCsv(log_path, h.log());
  std::ifstream in(log_path);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 17);
  std::remove(log_path.c_str());
}

TEST(house_dispatch, BadDispatchRejectedAndHouseKeepsOperating) {
  GeiHouse h(drawHouseParams(11, 52), day(), 11);
  gei::SimSeconds t = 10 * 3600;
  const FlexRange r = h.estimateRange(t);
  std::vector<double> short_d(11, 1.0);
  std::vector<double> nan_d(12, 1.0);
  nan_d[4] = std::nan("");
  std::vector<double> far_d = r.upper_kw;
  far_d[2] += 50.0;
  std::vector<double> near_d = r.upper_kw;
  near_d[0] += 0.2;  // slightly above: clipped, not rejected
  EXPECT_EQ(GeiHouse::validateDispatch(&short_d, r).verdict, DispatchCheck::Verdict::kRejected);
  EXPECT_EQ(GeiHouse::validateDispatch(&nan_d, r).verdict, DispatchCheck::Verdict::kRejected);
  EXPECT_EQ(GeiHouse::validateDispatch(&far_d, r).verdict, DispatchCheck::Verdict::kRejected);
  EXPECT_EQ(GeiHouse::validateDispatch(nullptr, r).verdict, DispatchCheck::Verdict::kRejected);
  const DispatchCheck ok = GeiHouse::validateDispatch(&near_d, r);
  EXPECT_EQ(ok.verdict, DispatchCheck::Verdict::kClipped);
  EXPECT_DOUBLE_EQ(ok.ref_kw[0], r.upper_kw[0]);
  EXPECT_NE(ok.reason.find("k=1"), std::string::npos) << ok.reason;
  // Outside by the MILP's own tolerance only: tracked as it is, not labelled a clip.
  std::vector<double> rounding = r.upper_kw;
  rounding[3] += 1e-7;
  EXPECT_EQ(GeiHouse::validateDispatch(&rounding, r).verdict, DispatchCheck::Verdict::kOk);

  for (const std::vector<double>* bad : {&short_d, &nan_d, &far_d}) {
    if (t != 10 * 3600) h.estimateRange(t);
    const MeterSample m = h.operate(t, true, bad);
    EXPECT_TRUE(std::isfinite(m.p_kw));
    EXPECT_EQ(m.log.mode, "min_consumption");
    EXPECT_EQ(m.log.dispatch_status.rfind("rejected: ", 0), 0u) << m.log.dispatch_status;
    EXPECT_GE(h.state().room_temp_c, h.params().comfort_min_c - 1e-5);
    EXPECT_LE(h.state().room_temp_c, h.params().comfort_max_c + 1e-5);
    t += 900;
  }
  h.estimateRange(t);
  EXPECT_EQ(h.operate(t, true, nullptr).log.dispatch_status, "rejected: no dispatch");
}

TEST(house_agent, BadParametersRejectedAtStart) {
  HouseParams p = drawHouseParams(11, 5);
  p.battery_capacity_kwh = -3.0;
  try {
    GeiHouse h(p, day(), 1);
    FAIL() << "expected InputError";
  } catch (const gei::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("battery_capacity_kwh"), std::string::npos) << e.what();
  }
}

TEST(house_fallback, InfeasibleStateFallsBackFlaggedNeverNaN) {
  // A room far above the band cannot be brought back in one step: every problem is
  // infeasible. The range falls back (passive, degenerate), the operation to the safe
  // controller, and nothing is NaN.
  GeiHouse h(drawHouseParams(11, 76), day(), 11);
  HouseState s = h.state();
  s.room_temp_c = 34.0;
  s.wall_temp_c.fill(36.0);
  h.setState(s);
  const gei::SimSeconds t = 11 * 3600;
  const FlexRange r = h.estimateRange(t);
  EXPECT_TRUE(r.fallback());
  EXPECT_EQ(r.source, RangeSource::kPassive);
  EXPECT_FALSE(r.message.empty());
  for (std::size_t j = 0; j < 12; ++j) {
    ASSERT_TRUE(std::isfinite(r.lower_kw[j]));
    EXPECT_LE(r.lower_kw[j], r.upper_kw[j]);
  }
  std::vector<double> d = r.lower_kw;
  const MeterSample m = h.operate(t, true, &d);
  EXPECT_EQ(m.source, OpSource::kSafeController);
  EXPECT_TRUE(std::isfinite(m.p_kw) && std::isfinite(m.q_kvar));
  EXPECT_LT(h.state().room_temp_c, 34.0) << "the safe controller cools at full power";
  EXPECT_EQ(m.log.op_source, "safe_controller");
  // Next step, a previous range exists: still infeasible -> previous range shifted.
  const FlexRange r2 = h.estimateRange(t + 900);
  EXPECT_TRUE(r2.fallback());
  for (std::size_t j = 0; j < 12; ++j) ASSERT_TRUE(std::isfinite(r2.lower_kw[j]) && std::isfinite(r2.upper_kw[j]));
}

TEST(house_agent, SameSeedSameRunDifferentSeedDifferentMeter) {
  auto run = [](std::uint64_t seed) {
    GeiHouse h(drawHouseParams(4, 20), day(), seed);
    std::vector<double> meter;
    for (gei::SimSeconds t = 10 * 3600; t < 11 * 3600; t += 900) {
      const FlexRange r = h.estimateRange(t);
      std::vector<double> mid(12);
      for (std::size_t j = 0; j < 12; ++j) mid[j] = 0.5 * (r.lower_kw[j] + r.upper_kw[j]);
      meter.push_back(h.operate(t, true, &mid).p_kw);
      meter.push_back(r.upper_kw[5]);
    }
    return meter;
  };
  const auto a = run(4), b = run(4), c = run(5);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);  // the forecast errors differ
}

// A house restored from its checkpoint after step 3 solves steps 4-8 exactly as the
// house that never stopped: same ranges, same meter, same state, bit for bit.
TEST(house_checkpoint, ARestoredHouseGoesOnBitForBit) {
  auto drive = [](GeiHouse& h, gei::SimSeconds t) {
    const FlexRange r = h.estimateRange(t);
    const bool served = t >= 9 * 3600 + 2 * 900;
    std::vector<double> mid(12);
    for (std::size_t j = 0; j < 12; ++j) mid[j] = 0.3 * r.lower_kw[j] + 0.7 * r.upper_kw[j];
    const MeterSample m = h.operate(t, served, served ? &mid : nullptr);
    std::vector<double> out = r.lower_kw;
    out.insert(out.end(), r.upper_kw.begin(), r.upper_kw.end());
    out.push_back(m.p_kw);
    out.push_back(m.q_kvar);
    out.push_back(h.state().battery_energy_kwh);
    out.push_back(h.state().room_temp_c);
    return out;
  };
  GeiHouse whole(drawHouseParams(11, 38), day(), 11);
  GeiHouse first(drawHouseParams(11, 38), day(), 11);
  gei::io::CheckpointWriter w;
  for (int k = 0; k < 4; ++k) {
    const gei::SimSeconds t = 9 * 3600 + k * 900;
    EXPECT_EQ(drive(whole, t), drive(first, t)) << k;
  }
  first.saveCheckpoint(w);
  GeiHouse restored(drawHouseParams(11, 38), day(), 11);
  restored.restoreCheckpoint(gei::io::CheckpointReader::parse(w.text(), "test"));
  GeiHouse fresh(drawHouseParams(11, 38), day(), 11);  // what a restart without it would do
  bool fresh_differs = false;
  for (int k = 4; k < 9; ++k) {
    const gei::SimSeconds t = 9 * 3600 + k * 900;
    const auto a = drive(whole, t), b = drive(restored, t), c = drive(fresh, t);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "step " << k << " value " << i;
    fresh_differs = fresh_differs || a != c;
  }
  EXPECT_TRUE(fresh_differs) << "a house started over must differ, or the test shows nothing";
  // Another house's checkpoint is refused, and leaves the house as it was.
  GeiHouse other(drawHouseParams(11, 50), day(), 11);
  const auto before = other.state().battery_energy_kwh;
  EXPECT_THROW(other.restoreCheckpoint(gei::io::CheckpointReader::parse(w.text(), "test")), gei::InputError);
  EXPECT_EQ(other.state().battery_energy_kwh, before);
}

TEST(house_battery, AtItsEnergyFloorTheBatteryStopsWhateverItsRampAndTheHousePlansFromThere) {
  // A battery trimmed onto its floor while discharging hard (it held a meter above its
  // plan): the plant stops it there (no energy from nowhere), and the house's NLPs, whose
  // ramp row starts from that power, still solve (before, every one of them was infeasible
  // and the house fell back to a range it could not meter).
  GeiHouse h(drawHouseParams(11, 111), day(), 11);
  const HouseParams& p = h.params();
  const double e_min = p.battery_soc_min_frac * p.battery_capacity_kwh;
  HouseState s = h.state();
  s.battery_energy_kwh = e_min + 0.05;
  s.battery_charge_kw = 0.0;
  s.battery_discharge_kw = p.battery_ramp_kw_per_step + 1.0;  // more than one ramp from idle
  ASSERT_LE(s.battery_discharge_kw, p.battery_discharge_max_kw);
  const HorizonInputs in = forecastInputs(p, day(), 11 * 3600 + 1800, 1, 900);
  HouseCommand cmd;
  cmd.battery_kw = -s.battery_discharge_kw;
  const PlantStep st = plantStep(p, s, in, 0, cmd);
  EXPECT_NEAR(st.next.battery_energy_kwh,
              s.battery_energy_kwh - in.dt_h * st.battery_discharge_kw / p.battery_discharge_eff, 1e-12)
      << "the energy balance holds: the battery delivered only what it had";

  s.battery_energy_kwh = e_min;
  h.setState(s);
  const gei::SimSeconds t = 11 * 3600 + 1800;
  const FlexRange r = h.estimateRange(t);
  EXPECT_EQ(r.source, RangeSource::kSolved) << r.message;
  for (std::size_t j = 0; j < r.lower_kw.size(); ++j) EXPECT_LE(r.lower_kw[j], r.upper_kw[j] + 1e-9);
  // A dispatch inside the range, so that the tracking NLP is solved from that state too.
  std::vector<double> d(r.lower_kw.size());
  for (std::size_t j = 0; j < d.size(); ++j) d[j] = 0.5 * (r.lower_kw[j] + r.upper_kw[j]);
  const MeterSample m = h.operate(t, true, &d);
  EXPECT_EQ(m.log.op_source, "solved");
  EXPECT_EQ(h.state().battery_discharge_kw, 0.0) << "an empty battery delivers nothing, whatever its ramp";
}
