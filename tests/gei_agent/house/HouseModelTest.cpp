// The house model's physics (plant and NLP rows agree), exact derivatives, and the
// battery bookkeeping.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gei_agent/house/HouseModel.h"
#include "gei_agent/house/HousePlant.h"
#include "gei_agent/house/NlpModel.h"

using namespace gei::house;

namespace {

HorizonInputs constantInputs(int n, double temp_out_c) {
  HorizonInputs in;
  in.dt_h = 0.25;
  for (int j = 0; j < n; ++j) {
    in.temp_out_c.push_back(temp_out_c);
    in.q_rad_wall_kw.push_back(0.0);
    in.q_rad_win_kw.push_back(0.0);
    in.q_int_kw.push_back(0.0);
    in.load_kw.push_back(1.0);
    in.pv_kw.push_back(0.0);
  }
  return in;
}

// The model's solution vector for a plant trajectory, to evaluate the NLP rows on it.
std::vector<double> vectorOf(const HouseProblem& hp, const HouseParams& p, const HouseState& s0,
                             const HorizonInputs& in, const HousePlan& plan) {
  std::vector<double> x = startPoint(hp, p, s0, in, &plan);
  return x;
}

}  // namespace

TEST(house_model, RoomRelaxesMonotonicallyToOutdoorWithHvacOff) {
  HouseParams p = drawHouseParams(3, 1);
  for (double t_out : {35.0, 10.0}) {
    HouseState s = initialState(p);
    s.room_temp_c = 23.0;
    s.wall_temp_c.fill(23.0);
    const HorizonInputs in = constantInputs(1, t_out);
    HouseCommand off;
    off.hvac_heat_kw = 0.0;
    double prev_gap = std::abs(t_out - s.room_temp_c);
    for (int k = 0; k < 4 * 24 * 5; ++k) {  // five days
      const PlantStep st = plantStep(p, s, in, 0, off);
      EXPECT_DOUBLE_EQ(st.hvac_kw, 0.0);
      const double gap = std::abs(t_out - st.next.room_temp_c);
      ASSERT_LT(gap, prev_gap) << "step " << k;  // strictly closer every step
      ASSERT_EQ((t_out - st.next.room_temp_c) > 0, t_out > 23.0) << "no overshoot";
      prev_gap = gap;
      s = st.next;
    }
    EXPECT_LT(prev_gap, 0.2) << "room reaches the outdoor temperature";
  }
}

TEST(house_model, PlantAndNlpRowsAreTheSameEquations) {
  // The safe controller's trajectory, simulated by the plant, must satisfy every row of
  // the NLP (to rounding): the planning model and the plant are one model.
  const HouseParams p = drawHouseParams(3, 7);
  const HouseState s0 = initialState(p);
  HorizonInputs in = constantInputs(12, 36.0);
  for (int j = 0; j < 12; ++j) {
    in.q_rad_wall_kw[static_cast<std::size_t>(j)] = 20.0 + j;
    in.q_rad_win_kw[static_cast<std::size_t>(j)] = 12.0;
    in.q_int_kw[static_cast<std::size_t>(j)] = 0.4;
    in.pv_kw[static_cast<std::size_t>(j)] = 4.0;
  }
  const HousePlan plan = safePlan(p, s0, in);
  const HouseProblem hp = buildHouseProblem(p, s0, in, HouseObjective::kLowerBound, nullptr);
  const std::vector<double> x = vectorOf(hp, p, s0, in, plan);
  std::vector<double> g(static_cast<std::size_t>(hp.model.numRows()));
  NlpEval(hp.model).constraints(x.data(), g.data());
  for (std::size_t r = 0; r < g.size(); ++r) {
    const auto& name = hp.model.row_names[r];
    if (name.rfind("Rule_E", 0) == 0) continue;  // smoothed split: checked in the battery test
    EXPECT_GE(g[r], hp.model.g_lo[r] - 1e-9) << name;
    EXPECT_LE(g[r], hp.model.g_hi[r] + 1e-9) << name;
  }
}

TEST(house_model, BatteryCycleConservesEnergyWithEfficiencies) {
  HouseParams p = drawHouseParams(3, 2);
  HouseState s = initialState(p);
  const HorizonInputs in = constantInputs(1, 25.0);
  const double e0 = s.battery_energy_kwh;
  double charged_kwh = 0.0, delivered_kwh = 0.0;
  // Charge 4 steps at 2 kW (within the ramp limit), rest one step, then discharge over
  // four steps until the energy is back at e0.
  ASSERT_GE(p.battery_ramp_kw_per_step, 2.0);
  HouseCommand cmd;
  for (int k = 0; k < 5; ++k) {
    cmd.battery_kw = k < 4 ? 2.0 : 0.0;
    const PlantStep st = plantStep(p, s, in, 0, cmd);
    EXPECT_DOUBLE_EQ(st.battery_charge_kw, cmd.battery_kw);
    EXPECT_DOUBLE_EQ(st.battery_discharge_kw, 0.0);
    charged_kwh += st.battery_charge_kw * in.dt_h;
    s = st.next;
  }
  EXPECT_NEAR(s.battery_energy_kwh - e0, p.battery_charge_eff * charged_kwh, 1e-12);
  // Discharge back to e0 exactly: the grid gets eta_C * eta_D of what it gave.
  const double stored = s.battery_energy_kwh - e0;
  const double pd_kw = stored * p.battery_discharge_eff / (4.0 * in.dt_h);  // four steps
  for (int k = 0; k < 4; ++k) {
    cmd.battery_kw = -pd_kw;
    const PlantStep st = plantStep(p, s, in, 0, cmd);
    EXPECT_NEAR(st.battery_discharge_kw, pd_kw, 1e-12);
    delivered_kwh += st.battery_discharge_kw * in.dt_h;
    s = st.next;
  }
  EXPECT_NEAR(s.battery_energy_kwh, e0, 1e-9);
  EXPECT_NEAR(delivered_kwh, p.battery_charge_eff * p.battery_discharge_eff * charged_kwh, 1e-9);

  // The NLP's Rule_E with the smoothed split agrees with the exact bookkeeping.
  const HorizonInputs in12 = constantInputs(12, 25.0);
  const HouseState s0 = initialState(p);
  HouseProblem hp = buildHouseProblem(p, s0, in12, HouseObjective::kLowerBound, nullptr);
  std::vector<double> x(static_cast<std::size_t>(hp.model.numVars()), 0.0);
  double e = s0.battery_energy_kwh;
  const double pb[12] = {3, 3, 1, 0, -1, -2.5, -2.5, 0, 0.5, 2, -0.2, 0};
  for (int j = 0; j < 12; ++j) {
    const double c = std::max(pb[j], 0.0), d = std::max(-pb[j], 0.0);
    e += in12.dt_h * (p.battery_charge_eff * c - d / p.battery_discharge_eff);
    x[static_cast<std::size_t>(hp.layout.var(j, HouseLayout::kBatteryKw))] = pb[j];
    x[static_cast<std::size_t>(hp.layout.var(j, HouseLayout::kEnergy))] = e;
  }
  std::vector<double> g(static_cast<std::size_t>(hp.model.numRows()));
  NlpEval(hp.model).constraints(x.data(), g.data());
  for (std::size_t r = 0; r < g.size(); ++r) {
    if (hp.model.row_names[r].rfind("Rule_E[", 0) != 0) continue;
    // Smoothing error per interval <= dt * |eta_C - 1/eta_D| / 2 * delta.
    EXPECT_NEAR(g[r], hp.model.g_lo[r], 0.25 * 0.06 * kBatterySmoothingKw) << hp.model.row_names[r];
  }
  // The split never charges and discharges at once beyond delta / 2.
  for (double v : {-5.0, -1e-3, 0.0, 1e-3, 5.0}) {
    EXPECT_LE(std::min(smoothChargeKw(v), smoothDischargeKw(v)), 0.5 * kBatterySmoothingKw + 1e-15);
    EXPECT_NEAR(smoothChargeKw(v) - smoothDischargeKw(v), v, 1e-12);
  }
}

TEST(house_model, ExactDerivativesMatchFiniteDifferences) {
  const HouseParams p = drawHouseParams(3, 9);
  const HouseState s0 = initialState(p);
  const HorizonInputs in = constantInputs(12, 34.0);
  std::vector<double> ref(12, 1.5);
  const HouseProblem hp = buildHouseProblem(p, s0, in, HouseObjective::kTrack, &ref);
  const NlpEval ev(hp.model);
  const int n = hp.model.numVars(), m = hp.model.numRows();
  std::mt19937_64 rng(5);
  std::vector<double> x(static_cast<std::size_t>(n)), lambda(static_cast<std::size_t>(m));
  for (int i = 0; i < n; ++i) {
    const double lo = hp.model.x_lo[static_cast<std::size_t>(i)], hi = hp.model.x_hi[static_cast<std::size_t>(i)];
    x[static_cast<std::size_t>(i)] = lo + (hi - lo) * static_cast<double>(rng() % 1000) / 1000.0;
  }
  for (auto& l : lambda) l = static_cast<double>(rng() % 2000) / 1000.0 - 1.0;
  // Jacobian.
  std::vector<double> jac(ev.jacRows().size());
  ev.jacobian(x.data(), jac.data());
  std::vector<double> dense(static_cast<std::size_t>(n * m), 0.0);
  for (std::size_t k = 0; k < jac.size(); ++k) {
    dense[static_cast<std::size_t>(ev.jacRows()[k] * n + ev.jacCols()[k])] += jac[k];
  }
  const double h = 1e-6;
  std::vector<double> g0(static_cast<std::size_t>(m)), g1(static_cast<std::size_t>(m));
  std::vector<double> grad0(static_cast<std::size_t>(n)), grad1(static_cast<std::size_t>(n));
  // Hessian of the Lagrangian, dense lower triangle.
  std::vector<double> hv(ev.hessRows().size());
  const double sigma = 0.7;
  ev.hessian(x.data(), sigma, lambda.data(), hv.data());
  std::vector<double> hd(static_cast<std::size_t>(n * n), 0.0);
  for (std::size_t k = 0; k < hv.size(); ++k) {
    const int r = ev.hessRows()[k], c = ev.hessCols()[k];
    hd[static_cast<std::size_t>(r * n + c)] += hv[k];
    if (r != c) hd[static_cast<std::size_t>(c * n + r)] += hv[k];
  }
  auto lagGrad = [&](const std::vector<double>& xx, std::vector<double>& out) {
    ev.gradient(xx.data(), out.data());
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] *= sigma;
    std::vector<double> jv(ev.jacRows().size());
    ev.jacobian(xx.data(), jv.data());
    for (std::size_t k = 0; k < jv.size(); ++k) {
      out[static_cast<std::size_t>(ev.jacCols()[k])] += lambda[static_cast<std::size_t>(ev.jacRows()[k])] * jv[k];
    }
  };
  double worst_j = 0.0, worst_h = 0.0;
  for (int i = 0; i < n; ++i) {
    std::vector<double> xp = x, xm = x;
    xp[static_cast<std::size_t>(i)] += h;
    xm[static_cast<std::size_t>(i)] -= h;
    ev.constraints(xp.data(), g1.data());
    ev.constraints(xm.data(), g0.data());
    for (int r = 0; r < m; ++r) {
      const double fd = (g1[static_cast<std::size_t>(r)] - g0[static_cast<std::size_t>(r)]) / (2 * h);
      worst_j = std::max(worst_j, std::abs(fd - dense[static_cast<std::size_t>(r * n + i)]));
    }
    lagGrad(xp, grad1);
    lagGrad(xm, grad0);
    for (int c = 0; c < n; ++c) {
      const double fd = (grad1[static_cast<std::size_t>(c)] - grad0[static_cast<std::size_t>(c)]) / (2 * h);
      worst_h = std::max(worst_h, std::abs(fd - hd[static_cast<std::size_t>(c * n + i)]));
    }
  }
  EXPECT_LT(worst_j, 1e-5);
  EXPECT_LT(worst_h, 1e-4);
}

TEST(house_model, ValidateCatchesBrokenModel) {
  NlpModel m;
  m.addVar("a", 1.0, 0.0);
  EXPECT_NE(m.validate(), "");
  NlpModel ok;
  const int a = ok.addVar("a", 0.0, 1.0), b = ok.addVar("b", 0.0, 1.0);
  const int r = ok.addRow("r", 0.0, 0.0);
  ok.bilin.push_back({r, a, b, 1.0});
  EXPECT_EQ(ok.validate(), "");
  ok.bilin.push_back({r, a, a, 1.0});
  EXPECT_NE(ok.validate(), "");
}
