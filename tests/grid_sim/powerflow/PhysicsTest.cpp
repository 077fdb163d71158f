#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/core/Error.h"
#include "common/feeder/DssParser.h"
#include "common/feeder/TapTable.h"
#include "grid_sim/powerflow/PowerFlowNetwork.h"

using namespace gei;
using powerflow::Complex;
using powerflow::PowerFlowNetwork;
using powerflow::PowerFlowResult;

namespace {

feeder::FeederModel ieee123(bool kersting_taps) {
  feeder::FeederModel m = feeder::loadDss("data/ieee123/ieee123.dss");
  if (kersting_taps) feeder::applyTaps(m, feeder::readTapsCsv("data/ieee123/kersting_taps.csv"), "taps");
  return m;
}

Complex expectedPhasor(double v_pu, double angle_deg, int phase) {
  return std::polar(v_pu, (angle_deg - 120.0 * (phase - 1)) * std::numbers::pi / 180.0);
}

// Nominal kW of the feeder loads on buses for which `pick` is true.
template <class F>
double nominalKw(const feeder::FeederModel& m, F pick) {
  double kw = 0;
  for (const auto& l : m.loads)
    if (pick(l.bus)) kw += l.kw;
  return kw;
}

double relBalance(const PowerFlowResult& r) {
  Complex src = 0;
  for (const auto& s : r.sources) src += s.total_kva;
  Complex rhs = r.load_kva + r.loss_kva + r.shunt_kva - r.injection_kva;
  return std::abs(src - rhs) / std::abs(src);
}

const std::vector<std::string> kSwitches = {"s1", "s2", "s3", "s4", "s5", "s6", "s7",
                                            "s8", "s9", "s10", "s11", "s12", "s13", "s14"};

}  // namespace

TEST(powerflow_physics, ZeroLoadGivesSourceVoltageEverywhere) {
  PowerFlowNetwork net(ieee123(false));
  net.setAllFeederLoads(false);
  for (const auto& c : net.feeder().capacitors) net.setCapacitor(c.name, false);
  net.setSources({{"tg", "150", 1.02, 10.0}});
  powerflow::PowerFlowOptions o;
  o.line_charging = false;
  auto r = net.solve(o);
  ASSERT_TRUE(r.converged()) << r.message;
  size_t all_nodes = 0;
  for (const auto& b : net.feeder().buses) all_nodes += b.phases.size();
  EXPECT_EQ(r.nodes.size(), all_nodes);  // every node, the open points' dummy buses included
  EXPECT_TRUE(r.deenergized.empty());
  double worst = 0;
  for (const auto& n : r.nodes) worst = std::max(worst, std::abs(n.v_pu - expectedPhasor(1.02, 10.0, n.phase)));
  EXPECT_LT(worst, 1e-6);
  // With line charging the only change is a tiny Ferranti rise.
  auto rc = net.solve();
  ASSERT_TRUE(rc.converged());
  double rise = 0;
  for (const auto& n : rc.nodes) rise = std::max(rise, std::abs(n.v_pu) - 1.02);
  EXPECT_GT(rise, 0.0);
  EXPECT_LT(rise, 1e-3);
}

TEST(powerflow_physics, PowerBalanceAtNominalLoad) {
  PowerFlowNetwork net(ieee123(true));
  auto r = net.solve();
  ASSERT_TRUE(r.converged()) << r.message;
  // IEEE 123 totals: about 3.5 MW of load, losses of some tens of kW.
  EXPECT_GT(r.load_kva.real(), 3000);
  EXPECT_GT(r.loss_kva.real(), 10);
  EXPECT_LT(r.loss_kva.real(), 200);
  EXPECT_LT(r.shunt_kva.imag(), -700);  // 750 kvar of capacitors near 1 pu
  EXPECT_LT(relBalance(r), 1e-6);
  // ... and with PV injections and a house replacing a feeder load.
  net.setPowerInjection("48", 1, 30, 0);
  net.setPowerInjection("48", 2, 30, 5);
  net.setFeederLoadsAtBus("65", false);
  net.setPowerInjection("65", 3, -25, -8);
  auto r2 = net.solve();
  ASSERT_TRUE(r2.converged());
  EXPECT_NEAR(r2.injection_kva.real(), 35, 1e-9);
  EXPECT_LT(relBalance(r2), 1e-6);
  // Injections with their own ids add up at a node; the same id replaces.
  net.setPowerInjection("PV6", "84", 3, 12, 0);
  net.setPowerInjection("house 84", "84", 3, -5, -1);
  net.setPowerInjection("house 84", "84", 3, -4, -1);
  auto r3 = net.solve();
  ASSERT_TRUE(r3.converged());
  EXPECT_NEAR(r3.injection_kva.real(), 35 + 12 - 4, 1e-9);
  net.removePowerInjection("PV6");
  EXPECT_NEAR(net.solve().injection_kva.real(), 35 - 4, 1e-9);
}

TEST(powerflow_physics, InjectionReplacesLoadExactly) {
  // Load S1a is 40 + j20 kW constant power on 1.a; the same power as a negative
  // injection must give the same voltages.
  PowerFlowNetwork a(ieee123(true)), b(ieee123(true));
  b.setFeederLoadsAtBus("1", false);
  b.setPowerInjection("1", 1, -40, -20);
  auto ra = a.solve(), rb = b.solve();
  ASSERT_TRUE(ra.converged() && rb.converged());
  double worst = 0;
  for (const auto& n : ra.nodes) worst = std::max(worst, std::abs(n.v_pu - *rb.voltage(n.bus, n.phase)));
  EXPECT_LT(worst, 1e-8);
  EXPECT_NEAR(std::abs(ra.sources[0].total_kva - rb.sources[0].total_kva), 0.0, 1e-3);
}

TEST(powerflow_physics, SourcelessIslandIsDeenergized) {
  PowerFlowNetwork net(ieee123(true));
  auto base = net.solve();
  net.setSwitch("sw3", false);  // 18-135 feeds 135, 35-51, 151
  auto r = net.solve();
  ASSERT_TRUE(r.converged()) << r.message;
  for (const std::string bus : {"135", "35", "42", "47", "49", "51", "151"}) {
    EXPECT_FALSE(r.voltage(bus, 1).has_value()) << bus;
    EXPECT_NE(std::find(r.deenergized.begin(), r.deenergized.end(), std::make_pair(bus, 1)), r.deenergized.end());
  }
  EXPECT_TRUE(r.voltage("18", 1).has_value());
  ASSERT_EQ(r.islands.size(), 1u);
  // The source delivers what those loads drew, less (within the loads' voltage
  // dependence and the losses they caused).
  double lost_kw = nominalKw(net.feeder(), [&](const std::string& b) { return !r.voltage(b, net.feeder().bus(b).phases[0]); });
  EXPECT_GT(lost_kw, 700);
  double drop = base.sources[0].total_kva.real() - r.sources[0].total_kva.real();
  EXPECT_NEAR(drop, lost_kw, 0.1 * lost_kw);
  EXPECT_LT(relBalance(r), 1e-6);
}

TEST(powerflow_physics, OpenSwitchCarriesNoCurrentBetweenTwoIslands) {
  PowerFlowNetwork net(feeder::loadDss("data/ieee123/ieee123_blackstart.dss"));
  for (const auto& s : kSwitches) net.setSwitch(s, false);
  // TG feeds B1 (S14); BESS1 at 51r feeds B4 (S5); S2 (18-135) open between
  // B2 (TG side through S1) and B4.
  for (const std::string s : {"s14", "s1", "s5"}) net.setSwitch(s, true);
  net.setSources({{"tg", "sourcebus", 1.0, 0.0}, {"bess1", "51r", 1.0, -5.0}});
  auto r = net.solve();
  ASSERT_TRUE(r.converged()) << r.message;
  ASSERT_EQ(r.islands.size(), 2u);
  EXPECT_EQ(r.line("s2"), nullptr);  // open: no flow reported
  ASSERT_NE(r.line("s5"), nullptr);
  // The two ends differ by several degrees: were S2 conducting, kA would flow.
  double da = std::abs(std::arg(*r.voltage("18", 1)) - std::arg(*r.voltage("135", 1))) * 180 / std::numbers::pi;
  EXPECT_GT(da, 3.0);
  // Each island balances on its own, so nothing crosses the open switch.
  for (const auto& isl : r.islands) {
    Complex rhs = isl.load_kva + isl.loss_kva + isl.shunt_kva - isl.injection_kva;
    EXPECT_LT(std::abs(isl.source_kva - rhs), 1e-6 * std::abs(isl.source_kva));
  }
  // BESS1's power all enters B4 through S5.
  const auto* bess = r.source("bess1");
  ASSERT_NE(bess, nullptr);
  Complex s5 = 0;
  for (auto x : r.line("s5")->s_from_kva) s5 += x;
  EXPECT_NEAR(std::abs(s5 - bess->total_kva), 0.0, 1e-3);
  // BESS1 carries B4's loads (nominal sum, within their voltage dependence and losses).
  const auto& isl = r.islands[static_cast<size_t>(bess->island)];
  double b4_kw = nominalKw(net.feeder(), [&](const std::string& b) {
    return std::find(isl.buses.begin(), isl.buses.end(), b) != isl.buses.end();
  });
  EXPECT_GT(b4_kw, 600);
  EXPECT_NEAR(bess->total_kva.real(), b4_kw, 0.1 * b4_kw);
}

TEST(powerflow_physics, FactorizationReusedUntilTopologyChanges) {
  PowerFlowNetwork net(ieee123(true));
  net.solve();
  net.solve();
  EXPECT_EQ(net.symbolicAnalyses(), 1);
  EXPECT_EQ(net.numericFactorizations(), 1);
  net.setTap("reg4a", 1.0);
  auto r = net.solve();
  EXPECT_EQ(net.symbolicAnalyses(), 1);
  EXPECT_EQ(net.numericFactorizations(), 2);
  EXPECT_TRUE(r.converged());
  net.setSwitch("sw2", false);
  net.solve();
  EXPECT_EQ(net.symbolicAnalyses(), 2);
  // New set points at the same source bus need no new factorization.
  net.setSources({{"tg", "150", 1.01, 2.0}});
  auto r2 = net.solve();
  EXPECT_EQ(net.symbolicAnalyses(), 2);
  EXPECT_EQ(net.numericFactorizations(), 3);
  EXPECT_NEAR(std::abs(*r2.voltage("150", 2)), 1.01, 1e-12);
  EXPECT_NEAR(std::arg(*r2.voltage("150", 1)) * 180 / std::numbers::pi, 2.0, 1e-9);
}

TEST(powerflow_physics, NonConvergenceIsReportedNotReturned) {
  PowerFlowNetwork net(ieee123(true));
  net.setLoadScale(40.0);  // far beyond the feeder's transfer limit
  auto r = net.solve();
  EXPECT_FALSE(r.converged());
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.max_mismatch_kva, 1e-4);
  EXPECT_TRUE(r.nodes.empty());
  EXPECT_FALSE(r.message.empty());
}

TEST(powerflow_physics, BadRequestsAreInputErrors) {
  PowerFlowNetwork net(ieee123(true));
  EXPECT_THROW(net.setSwitch("nope", false), InputError);
  EXPECT_THROW(net.setPowerInjection("2", 1, 1, 0), InputError);  // bus 2 has phase b only
  EXPECT_THROW(net.setSources({{"a", "zz", 1.0, 0.0}}), InputError);
  EXPECT_THROW(net.setSources({{"a", "1", 1.0, 0.0}, {"b", "1", 1.0, 0.0}}), InputError);
}

TEST(powerflow_physics, WithoutSourcesEverythingIsDeenergized) {
  PowerFlowNetwork net(feeder::loadDss("data/ieee123/ieee123_blackstart.dss"));
  net.setSources({});
  auto r = net.solve();
  EXPECT_TRUE(r.converged());
  EXPECT_TRUE(r.nodes.empty());
  EXPECT_TRUE(r.islands.empty());
  size_t all_nodes = 0;
  for (const auto& b : net.feeder().buses) all_nodes += b.phases.size();
  EXPECT_EQ(r.deenergized.size(), all_nodes);
  EXPECT_EQ(r.load_kva, Complex(0.0));
  // A GFM alone on its bus (S5 open) energizes only that bus.
  net.setSwitch("s5", false);
  net.setSources({{"bess1", "51r", 1.0, 0.0}});
  auto r1 = net.solve();
  ASSERT_TRUE(r1.converged());
  EXPECT_EQ(r1.nodes.size(), 3u);
  EXPECT_NEAR(std::abs(r1.sources[0].total_kva), 0.0, 1e-9);
}
