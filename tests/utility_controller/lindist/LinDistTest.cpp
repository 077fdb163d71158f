#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/core/Error.h"
#include "common/feeder/DssParser.h"
#include "common/feeder/TapTable.h"
#include "grid_sim/powerflow/PowerFlowNetwork.h"
#include "utility_controller/lindist/LinDistModel.h"
#include "utility_controller/lindist/LinDistSolve.h"

using namespace gei;
using lindist::LinDistModel;

namespace {

feeder::FeederModel ieee123() {
  feeder::FeederModel m = feeder::loadDss("data/ieee123/ieee123.dss");
  feeder::applyTaps(m, feeder::readTapsCsv("data/ieee123/kersting_taps.csv"), "taps");
  return m;
}

std::vector<lindist::NodalPower> nominalPowers(const LinDistModel& m, double scale) {
  std::vector<lindist::NodalPower> p = m.nominal_loads;
  for (auto& x : p) x.p_kw *= scale, x.q_kvar *= scale;
  p.insert(p.end(), m.capacitors.begin(), m.capacitors.end());
  return p;
}

std::vector<bool> closedFlags(const LinDistModel& m, const powerflow::PowerFlowNetwork& net) {
  std::vector<bool> c;
  for (const auto& b : m.branches) c.push_back(b.kind == lindist::BranchKind::Transformer || net.isClosed(b.name));
  return c;
}

// Largest |V| difference over the nodes energized in the AC solution; also
// checks both agree on which nodes are energized.
double compare(const LinDistModel& m, const lindist::LinDistSolution& lin, const powerflow::PowerFlowResult& ac,
               std::string& where) {
  double worst = 0;
  size_t energized = 0;
  for (size_t b = 0; b < m.bus_names.size(); ++b)
    for (int p : m.bus_phases[b]) {
      auto v = ac.voltage(m.bus_names[b], p);
      EXPECT_EQ(v.has_value(), static_cast<bool>(lin.energized[b])) << m.bus_names[b];
      if (!v) continue;
      ++energized;
      double d = std::abs(std::abs(*v) - lin.v_pu[b][static_cast<size_t>(p - 1)]);
      if (d > worst) worst = d, where = m.bus_names[b] + "." + std::to_string(p);
    }
  EXPECT_EQ(energized, ac.nodes.size());
  return worst;
}

}  // namespace

TEST(lindist_model, CouplingMatricesFromLineImpedance) {
  feeder::FeederModel f = ieee123();
  LinDistModel m = lindist::buildLinDistModel(f, 1000.0);
  const auto& br = m.branches[static_cast<size_t>(m.branchIndex("l115"))];
  const auto& l = f.lines[static_cast<size_t>(f.lineIndex("l115"))];
  // Diagonal: Rbar = R, Xbar = X.
  EXPECT_NEAR(br.rbar_ohm[0][0], l.z_ohm(0, 0).real(), 1e-12);
  EXPECT_NEAR(br.xbar_ohm[1][1], l.z_ohm(1, 1).imag(), 1e-12);
  // Off-diagonal a-b: Z_ab * alpha^(b - a), alpha = e^{-j120}: Re = -r/2 + x sqrt(3)/2.
  double r = l.z_ohm(0, 1).real(), x = l.z_ohm(0, 1).imag();
  EXPECT_NEAR(br.rbar_ohm[0][1], -0.5 * r + std::sqrt(3.0) / 2 * x, 1e-12);
  EXPECT_NEAR(br.xbar_ohm[0][1], -0.5 * x - std::sqrt(3.0) / 2 * r, 1e-12);
  // pu on 1000 kVA per phase and 2.4018 kV.
  double zb = std::pow(4160 / std::sqrt(3.0), 2) / 1e6;
  EXPECT_NEAR(br.rbar_pu[0][0], br.rbar_ohm[0][0] / zb, 1e-12);
  // A 1-phase line has only its own phase.
  const auto& l1 = m.branches[static_cast<size_t>(m.branchIndex("l1"))];
  EXPECT_EQ(l1.phases, std::vector<int>{2});
  EXPECT_EQ(l1.rbar_ohm[0][0], 0.0);
  // Regulator bank reg4 (160 -> 160r): one branch, taps as ratios.
  const auto& reg4 = m.branches[static_cast<size_t>(m.branchIndex("reg4"))];
  EXPECT_EQ(reg4.kind, lindist::BranchKind::Transformer);
  EXPECT_EQ(reg4.phases, (std::vector<int>{1, 2, 3}));
  EXPECT_NEAR(reg4.ratio[0], 1.05, 1e-12);
  EXPECT_NEAR(reg4.ratio[2], 1.03125, 1e-12);
  // Incidence: every branch leaves one bus and enters another.
  EXPECT_EQ(m.incidence.size(), 2 * m.branches.size());
  // A delta load splits into two phases and keeps its total power.
  double p = 0, q = 0;
  int bus35 = m.busIndex("35");
  for (const auto& n : m.nominal_loads)
    if (n.bus == bus35) p += n.p_kw, q += n.q_kvar;
  EXPECT_NEAR(p, 40.0, 1e-9);
  EXPECT_NEAR(q, 20.0, 1e-9);
}

TEST(lindist_vs_ac, Ieee123AtNominalLoad) {
  powerflow::PowerFlowNetwork net(ieee123());
  auto ac = net.solve();
  ASSERT_TRUE(ac.converged()) << ac.message;
  LinDistModel m = lindist::buildLinDistModel(net.feeder());
  auto lin = lindist::solveLinDist(m, closedFlags(m, net), {{"150", 1.0}}, nominalPowers(m, 1.0));
  std::string where;
  double worst = compare(m, lin, ac, where);
  std::printf("LinDist3Flow vs AC, IEEE 123 nominal load: max |dV| %.5f pu at %s\n", worst, where.c_str());
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(worst, 1e-5);  // a linear model is not exact: the comparison is real
}

TEST(lindist_vs_ac, PartlyRestoredFeederWithTwoGfmIslands) {
  feeder::FeederModel f = feeder::loadDss("data/ieee123/ieee123_blackstart.dss");
  feeder::applyTaps(f, feeder::readTapsCsv("data/ieee123/kersting_taps.csv"), "taps");
  powerflow::PowerFlowNetwork net(f);
  for (const std::string s : {"s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12", "s13", "s14"})
    net.setSwitch(s, false);
  // BESS1 (51r) restores B4 and B2 (S5, S2); BESS2 (89r) restores B11 and B9 (S13, S12).
  for (const std::string s : {"s5", "s2", "s13", "s12"}) net.setSwitch(s, true);
  net.setSources({{"bess1", "51r", 1.0, 0.0}, {"bess2", "89r", 1.02, -3.0}});
  net.setLoadScale(0.3);
  auto ac = net.solve();
  ASSERT_TRUE(ac.converged()) << ac.message;
  ASSERT_EQ(ac.islands.size(), 2u);
  LinDistModel m = lindist::buildLinDistModel(net.feeder());
  auto lin = lindist::solveLinDist(m, closedFlags(m, net), {{"51r", 1.0}, {"89r", 1.02}}, nominalPowers(m, 0.3));
  for (int island = 0; island < 2; ++island) {
    double worst = 0, lowest = 10;
    std::string where;
    for (size_t b = 0; b < m.bus_names.size(); ++b) {
      if (lin.island_of_bus[b] != island) continue;
      for (int p : m.bus_phases[b]) {
        auto v = ac.voltage(m.bus_names[b], p);
        ASSERT_TRUE(v.has_value()) << m.bus_names[b];
        lowest = std::min(lowest, std::abs(*v));
        double d = std::abs(std::abs(*v) - lin.v_pu[b][static_cast<size_t>(p - 1)]);
        if (d > worst) worst = d, where = m.bus_names[b] + "." + std::to_string(p);
      }
    }
    std::printf("LinDist3Flow vs AC, island %d (%s): max |dV| %.5f pu at %s (lowest AC voltage %.4f pu)\n", island,
                island == 0 ? "BESS1" : "BESS2", worst, where.c_str(), lowest);
    EXPECT_LT(worst, 0.01);
  }
  std::string where;
  compare(m, lin, ac, where);  // same energized set, nothing outside the islands
}

TEST(lindist_solve, LoopsAndSharedIslandsAreRejected) {
  feeder::FeederModel f = feeder::loadDss("data/ieee123/ieee123_blackstart.dss");
  LinDistModel m = lindist::buildLinDistModel(f);
  std::vector<bool> closed(m.branches.size(), true);
  EXPECT_THROW(lindist::solveLinDist(m, closed, {{"51r", 1.0}, {"89r", 1.0}}, {}), InputError);
  closed[static_cast<size_t>(m.branchIndex("sw8"))] = true;  // closing the tie 54-94 makes a loop
  EXPECT_THROW(lindist::solveLinDist(m, closed, {{"sourcebus", 1.0}}, {}), InputError);
}
