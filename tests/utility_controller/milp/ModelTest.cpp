#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "common/core/Error.h"
#include "tests/utility_controller/milp/SmallFeeder.h"
#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/BlackStartPlanner.h"
#include "utility_controller/milp/CbcAdapter.h"
#include "utility_controller/milp/MilpModel.h"

namespace gei::milp {
namespace {

using test::SmallFeeder;

// G (GFM) --S1-- B1 {1, 2} with GEI houses.
SmallFeeder oneBlockFeeder() {
  SmallFeeder f(4);
  const int g = f.block("G");
  const int b1 = f.block("B1");
  const int bg = f.bus("g", g, true);
  const int n1 = f.bus("1", b1);
  const int n2 = f.bus("2", b1);
  f.line(n1, n2);
  f.sw("S1", SwitchKind::Esw, bg, n1);
  f.gfm("BESS1", bg);
  f.geiHouse("h1", n2, 1.0, 4.0);
  return f;
}

TEST(milp_model, CheckFindsTheViolatedRow) {
  MilpModel m;
  const int a = m.addColumn("a", 0, 10);
  const int b = m.addBinary("b");
  m.addRow("a_le_5b", -kInf, 0.0, {{a, 1.0}, {b, -5.0}});
  EXPECT_TRUE(m.validate().empty());
  EXPECT_LT(m.check({3.0, 1.0}).max_abs, 1e-12);
  const auto v = m.check({3.0, 0.0});
  EXPECT_NEAR(v.max_abs, 3.0, 1e-12);
  EXPECT_EQ(v.where, "a_le_5b");
  EXPECT_NEAR(m.check({1.0, 0.5}).max_abs, 0.5, 1e-12);  // integrality
}

TEST(milp_model, LpRelaxationBoundsTheMilpFromAbove) {
  // max b + a with 2b <= 1 and a <= 0.25: the MILP has b = 0 (0.25), its LP b = 0.5 (0.75).
  MilpModel m;
  const int b = m.addBinary("b", 1.0);
  const int a = m.addColumn("a", 0.0, 0.25, 1.0);
  m.addRow("half", -kInf, 1.0, {{b, 2.0}});
  EXPECT_NEAR(lpRelaxationBound(m), 0.75, 1e-9);
  const auto milp = solveWithCbc(m, SolveOptions{});
  ASSERT_EQ(milp.status, SolveStatus::Optimal);
  EXPECT_NEAR(milp.objective, 0.25, 1e-9);
  EXPECT_LE(milp.objective, lpRelaxationBound(m));
  // A model whose LP is infeasible has no finite bound.
  m.addRow("impossible", 1.0, kInf, {{a, 1.0}});
  EXPECT_EQ(lpRelaxationBound(m), kInf);
}

TEST(milp_model, ValidateReportsBadModels) {
  MilpModel m;
  const int a = m.addColumn("a", 1, 0);
  m.addColumn("a", 0, 1);
  m.addRow("r", 0, 1, {{a, 1.0}, {7, 1.0}});
  const auto p = m.validate();
  EXPECT_GE(p.size(), 3u);
}

TEST(milp_model, BadInputNamesTheField) {
  auto f = oneBlockFeeder();
  f.in.houses[0].upper_kw.pop_back();
  try {
    buildBlackStartModel(f.in);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("houses[0].upper_kw"), std::string::npos) << e.what();
  }
}

TEST(milp_model, RowsCarryReadableNames) {
  const auto m = buildBlackStartModel(oneBlockFeeder().in);
  EXPECT_TRUE(m.milp.validate().empty());
  bool found = false;
  for (const auto& r : m.milp.rows) found = found || r.name == "rocof_bound_up[gfm=BESS1,k=3]";
  EXPECT_TRUE(found);
}

TEST(milp_model, EnergizesBlockByBlock) {
  const auto r = planStep(oneBlockFeeder().in);
  ASSERT_EQ(r.outcome.status, SolveStatus::Optimal) << r.log.front();
  const auto& p = r.plan;
  // Interval 1: the GFM block starts; S1 can close only once G was live (interval 2).
  EXPECT_TRUE(p.block_energized[0][0]);
  EXPECT_FALSE(p.switch_closed[0][0]);
  EXPECT_TRUE(p.switch_closed[0][1]);
  EXPECT_TRUE(p.block_energized[1][1]);
  EXPECT_NEAR(p.houses[0].dispatch_kw[0], 0.0, 1e-6);
  for (int k = 1; k < 4; ++k) EXPECT_NEAR(p.houses[0].dispatch_kw[k], 4.0, 1e-5);
  EXPECT_NEAR(p.servedEnergyKwh(), 3 * 4.0 * 0.25, 1e-4);
  EXPECT_LE(r.outcome.max_violation, 1e-5);
}

// Power_capacity_limit: the inscribed 16-gon never exceeds the rating and
// reaches at least cos(pi/16) of it, whatever the direction of (P, Q).
TEST(milp_polygon, ErrorWithinStatedBound) {
  EXPECT_NEAR(polygonRadialError(16), 1.0 - std::cos(std::numbers::pi / 16), 1e-15);
  EXPECT_LT(polygonRadialError(16), 0.0193);
  EXPECT_LT(polygonRadialError(12), 0.0341);
  for (double ratio : {0.0, 0.2, 0.4142, 1.0}) {
    SmallFeeder f(2);
    const int g = f.block("G", true, 0);
    const int bg = f.bus("g", g, true);
    auto& gfm = f.gfm("BESS1", bg, 30.0, 100.0);
    gfm.qss_max_dev_hz = 100.0;
    gfm.p_now_kw = 0.0;
    // One big GEI house at the GFM bus: served power limited only by the polygon.
    f.geiHouse("h", bg, 0.0, 100.0).kvar_per_kw = ratio;
    const auto r = planStep(f.in);
    ASSERT_EQ(r.outcome.status, SolveStatus::Optimal);
    for (int p = 0; p < 3; ++p) {
      const double P = r.plan.gfms[0].p_kw[p][0], Q = r.plan.gfms[0].q_kvar[p][0];
      const double s = std::hypot(P, Q);
      EXPECT_LE(s, 10.0 + 1e-6) << "ratio " << ratio;
      EXPECT_GE(s, 10.0 * (1.0 - polygonRadialError(16)) - 1e-6) << "ratio " << ratio;
    }
  }
}

}  // namespace
}  // namespace gei::milp
