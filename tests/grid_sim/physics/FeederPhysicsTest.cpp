// FeederPhysics on the five-house scenario (full modified IEEE 123 feeder, 2 GFMs).
// Blocks: G1 {51r} -S5- B4 {..38, 50, 51, 135..} -S2- B2 -S1- B1 {..13, 150r..} -S7 (SSW)-
// B6 {..59, 152..} -S8- B9 -S12- B11 {..89, 90..} -S13- G2 {89r}; B1 -S14 (SSW)- TG {150}.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "common/scenario/ScenarioLoader.h"
#include "common/dynamics/VsgAlgebra.h"
#include "grid_sim/physics/FeederPhysics.h"

namespace gei::physics {
namespace {

using gridsim::Topology;
using Meter = std::map<int, std::pair<double, double>>;

class physics_FeederPhysics : public ::testing::Test {
 protected:
  physics_FeederPhysics() : s_(scenario::loadScenario("tests/data/scenarios/five_houses.yaml")) {}

  const StepPhysics& step(FeederPhysics& phys, const Topology& topo, const Meter& meter,
                          std::vector<double> shift = {0.0, 0.0}) {
    return phys.advance(topo, meter, std::vector<double>(s_.pvs.size(), 0.0), shift, s_.dt_s);
  }
  int sw(const std::string& name) const {
    for (size_t i = 0; i < s_.switches.size(); ++i)
      if (s_.switches[i].name == name) return static_cast<int>(i);
    return -1;
  }
  // Two islands: BESS1 with B4, B2, B1 and BESS2 with B11, B9, B6.
  void twoIslands(Topology& topo) {
    ASSERT_TRUE(topo.closeSwitches({"S5", "S2", "S1", "S13", "S12", "S8"}).empty());
    ASSERT_NE(topo.islandOfGfm(0), topo.islandOfGfm(1));
  }
  // Two islands after one step with BESS1 0.001 Hz fast: ~36 deg apart in angle.
  FeederPhysics angleApart(Topology& topo, double assist_slip_hz) {
    PhysicsOptions o;
    o.assist_slip_hz = assist_slip_hz;
    FeederPhysics phys = FeederPhysics::fromScenario(s_, o);
    twoIslands(topo);
    step(phys, topo, {}, {0.001, 0.0});
    return phys;
  }
  std::string closeWith(Topology& topo, const FeederPhysics& phys, const std::string& name) {
    auto r = topo.closeSwitches({name}, [&](int i) { return phys.syncCheck(i, topo); });
    return r.empty() ? std::string{} : r.front().reason;
  }

  scenario::Scenario s_;
};

TEST_F(physics_FeederPhysics, BlockPickupMatchesVsgAlgebra) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  ASSERT_TRUE(topo.closeSwitches({"S5"}).empty());
  ASSERT_TRUE(topo.pickUp({38, 50}).empty());
  const auto& r = step(phys, topo, {{38, {5.0, 1.0}}, {50, {4.0, 1.0}}});
  ASSERT_TRUE(r.ac_converged) << r.ac_message;
  const auto& g = r.gfms[0];
  // The GFM carries the houses plus the line losses of the island.
  EXPECT_GT(g.p_kw, 9.0);
  EXPECT_LT(g.p_kw, 9.3);
  EXPECT_NEAR(g.dp_kw, g.p_kw, 0.01);
  EXPECT_DOUBLE_EQ(g.f_start_hz, 60.0);
  // Nadir and RoCoF of the simulated pickup vs nad_frequency and RoCoF_frequency.
  EXPECT_LT(g.sim_nadir_hz, 60.0);
  EXPECT_NEAR(g.sim_nadir_hz - 60.0, g.pred_nadir_hz - 60.0, 0.02 * std::abs(g.pred_nadir_hz - 60.0));
  EXPECT_LT(g.sim_rocof_hz_s, 0.0);
  EXPECT_NEAR(g.sim_rocof_hz_s, g.pred_rocof_hz_s, 0.02 * std::abs(g.pred_rocof_hz_s));
  EXPECT_NEAR(g.sim_qss_hz, g.pred_qss_hz, 1e-4);
  EXPECT_NEAR(g.f_hz, dynamics::qssFrequencyHz(g.p_kw, {24.5, 5, 20, 100, 0.5}), 1e-3);
  // The other GFM is alone at no load.
  EXPECT_NEAR(r.gfms[1].f_hz, 60.0, 1e-9);
  EXPECT_NEAR(r.gfms[1].p_kw, 0.0, 0.05);
}

TEST_F(physics_FeederPhysics, SocFollowsDeliveredEnergy) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  ASSERT_TRUE(topo.closeSwitches({"S5"}).empty());
  ASSERT_TRUE(topo.pickUp({38, 50}).empty());
  const double e0 = phys.energyKwh(0);
  double ac_kwh = 0, delivered = 0;
  for (int k = 0; k < 3; ++k) {
    const auto& r = step(phys, topo, {{38, {3.0 + k, 0.5}}, {50, {2.0, 0.5}}});
    ASSERT_TRUE(r.ac_converged) << r.ac_message;
    ac_kwh += r.gfms[0].p_kw * s_.dt_s / 3600.0;
    delivered += r.gfms[0].delivered_kwh;
    EXPECT_NEAR(r.gfms[0].soc, r.gfms[0].energy_kwh / s_.gfms[0].e_max_kwh, 1e-12);
  }
  EXPECT_NEAR(e0 - phys.energyKwh(0), delivered, 1e-9);
  // The simulated energy is the network's power over the interval (the few seconds of
  // transient after each step change it by far less than 0.5 %).
  EXPECT_NEAR(delivered, ac_kwh, 0.005 * ac_kwh);
  EXPECT_GT(delivered, 3.0);
}

TEST_F(physics_FeederPhysics, LightlyLoadedIslandVoltagesInBand) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  ASSERT_TRUE(topo.closeSwitches({"S5", "S2", "S1"}).empty());
  ASSERT_TRUE(topo.pickUp({38, 50}).empty());
  const auto& r = step(phys, topo, {{38, {4.0, 1.0}}, {50, {3.0, 0.5}}});
  ASSERT_TRUE(r.ac_converged) << r.ac_message;
  ASSERT_GT(r.voltages.size(), 50u);
  for (const auto& v : r.voltages) {
    EXPECT_GE(v.v_pu, 0.95) << v.bus << "." << v.phase;
    EXPECT_LE(v.v_pu, 1.05) << v.bus << "." << v.phase;
  }
  EXPECT_EQ(r.violations.voltage, 0);
  EXPECT_EQ(r.violations.total(), 0);
  EXPECT_LT(r.v_min_pu, 1.0);  // the load pulls voltages below the GFM's 1.0 pu
  ASSERT_TRUE(phys.voltagePu("38", 2).has_value());
  EXPECT_LT(*phys.voltagePu("38", 2), 1.0);
  EXPECT_FALSE(phys.voltagePu("59", 2).has_value());  // B6 is dead
  EXPECT_GT(r.loss_kw, 0.0);
}

TEST_F(physics_FeederPhysics, DeenergizedBusesHaveNoVoltages) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  ASSERT_TRUE(topo.closeSwitches({"S5"}).empty());
  const auto& r = step(phys, topo, {});
  ASSERT_TRUE(r.ac_converged) << r.ac_message;
  std::set<std::string> buses;
  for (const auto& v : r.voltages) buses.insert(v.bus);
  EXPECT_TRUE(buses.count("51r"));
  EXPECT_TRUE(buses.count("38"));
  EXPECT_TRUE(buses.count("89r"));  // BESS2 energizes its own bus
  for (const auto& v : r.voltages) {
    const int b = s_.blockOfBus(v.bus);
    ASSERT_GE(b, 0) << v.bus;  // no TG: its source bus is dead
    EXPECT_TRUE(topo.blockEnergized(b)) << v.bus;
  }
  for (const char* dead : {"13", "59", "90", "150", "150r", "sourcebus", "99"}) EXPECT_FALSE(buses.count(dead)) << dead;
}

TEST_F(physics_FeederPhysics, MergedIslandsShareOneFrequency) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  twoIslands(topo);
  ASSERT_TRUE(topo.pickUp({38, 90}).empty());
  const Meter meter{{38, {5.0, 1.0}}, {90, {2.0, 0.5}}};
  const auto& r1 = step(phys, topo, meter);
  ASSERT_TRUE(r1.ac_converged) << r1.ac_message;
  ASSERT_GT(std::abs(r1.gfms[0].f_hz - r1.gfms[1].f_hz), 0.05);  // different loads, different QSS
  EXPECT_EQ(closeWith(topo, phys, "S7"), "");
  ASSERT_EQ(topo.islandOfGfm(0), topo.islandOfGfm(1));
  const auto& r2 = step(phys, topo, meter);
  ASSERT_TRUE(r2.ac_converged) << r2.ac_message;
  EXPECT_EQ(r2.gfms[0].f_hz, r2.gfms[1].f_hz);
  EXPECT_EQ(r2.gfms[0].f_start_hz, r2.gfms[1].f_start_hz);
  // Equal droops share the load equally (the slack's share differs by the losses' change).
  EXPECT_NEAR(r2.gfms[0].p_kw, r2.gfms[1].p_kw, 0.2);
  EXPECT_NEAR(r2.gfms[0].p_kw + r2.gfms[1].p_kw, r1.gfms[0].p_kw + r1.gfms[1].p_kw, 0.3);
  // The merged QSS is the mean of the two islands' (equal droops), and the algebra agrees.
  EXPECT_NEAR(r2.gfms[0].f_hz, 0.5 * (r1.gfms[0].f_hz + r1.gfms[1].f_hz), 0.01);
  EXPECT_NEAR(r2.gfms[0].sim_qss_hz, r2.gfms[0].pred_qss_hz, 1e-4);
  // One voltage source for the merged island: one angle reference, so 13 and 152 (S7's
  // ends) are at nearly the same angle.
  double a13 = 0, a152 = 0;
  for (const auto& v : r2.voltages) {
    if (v.bus == "13" && v.phase == 1) a13 = v.angle_deg;
    if (v.bus == "152" && v.phase == 1) a152 = v.angle_deg;
  }
  EXPECT_NEAR(a13, a152, 0.5);
}

TEST_F(physics_FeederPhysics, SswRefusedAtHalfHertzAndClosesWithinLimits) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  twoIslands(topo);
  // Frequency reference shifts put the islands 0.5 Hz apart.
  const auto& r1 = step(phys, topo, {}, {0.25, -0.25});
  ASSERT_NEAR(r1.gfms[0].f_hz - r1.gfms[1].f_hz, 0.5, 1e-6);
  EXPECT_EQ(r1.gfms[0].shift_step_hz, 0.25);  // a reference step, not a load step
  EXPECT_EQ(r1.gfms[1].shift_step_hz, -0.25);
  const std::string why = closeWith(topo, phys, "S7");
  EXPECT_NE(why.find("frequency difference"), std::string::npos) << why;
  EXPECT_NE(why.find("0.500"), std::string::npos) << why;
  EXPECT_FALSE(topo.switchClosed(sw("S7")));
  EXPECT_NE(topo.islandOfGfm(0), topo.islandOfGfm(1));
  // Back within 0.1 Hz: the synchronizer closes inside the step.
  const auto& r2 = step(phys, topo, {}, {0.05, -0.05});
  ASSERT_NEAR(r2.gfms[0].f_hz - r2.gfms[1].f_hz, 0.1, 1e-6);
  EXPECT_EQ(phys.syncCheck(sw("S7"), topo), "");
  EXPECT_EQ(closeWith(topo, phys, "S7"), "");
  EXPECT_TRUE(topo.switchClosed(sw("S7")));
}

TEST_F(physics_FeederPhysics, SynchronizerClosesWhenTheSimulatedIslandsMeetTheWindow) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  twoIslands(topo);
  step(phys, topo, {}, {0.25, -0.25});  // last interval ended 0.5 Hz apart
  EXPECT_TRUE(topo.joinsTwoIslands(sw("S7")));
  EXPECT_FALSE(topo.joinsTwoIslands(sw("S5")));  // already closed
  EXPECT_NE(phys.syncCheck(sw("S7"), topo).find("frequency difference"), std::string::npos);
  // The shifts kept: 0.5 Hz apart over the whole interval.
  const auto no_pv = std::vector<double>(s_.pvs.size(), 0.0);
  {
    Topology t = topo;
    const auto c = phys.synchronize(t, {"S7"}, {}, no_pv, {0.25, -0.25}, s_.dt_s);
    ASSERT_EQ(c.size(), 1u);
    EXPECT_FALSE(c[0].closed);
    EXPECT_NE(c[0].reason.find("frequency difference above the limit"), std::string::npos) << c[0].reason;
    EXPECT_NE(c[0].reason.find("0.500"), std::string::npos) << c[0].reason;
    EXPECT_FALSE(t.switchClosed(sw("S7")));
  }
  // A served load in one island: it comes in with the close.
  ASSERT_TRUE(topo.pickUp({38}).empty());
  // This interval's shifts bring both towards 60 Hz: the synchronizer waits until the
  // slip is inside 0.3 Hz and the angle inside 20 deg, then closes.
  const Meter light{{38, {2.0, 0.2}}};
  const auto c = phys.synchronize(topo, {"S7"}, light, no_pv, {0.0, 0.0}, s_.dt_s);
  ASSERT_EQ(c.size(), 1u);
  ASSERT_TRUE(c[0].closed) << c[0].reason;
  EXPECT_TRUE(topo.switchClosed(sw("S7")));
  EXPECT_GT(c[0].t_close_s, 0.0);
  EXPECT_LT(c[0].t_close_s, s_.dt_s);
  EXPECT_LE(std::abs(c[0].angle_deg), s_.synchronism.angle_deg + 1e-9);
  EXPECT_LE(std::abs(c[0].slip_hz), s_.synchronism.frequency_hz + 1e-9);
  // The interval runs as two islands up to the close: each GFM starts from its own
  // island's frequency (60.25 and 59.75 Hz), not their merged mean, and ends as one.
  const auto& r = step(phys, topo, light, {0.0, 0.0});
  ASSERT_TRUE(r.ac_converged) << r.ac_message;
  EXPECT_NEAR(r.gfms[0].f_start_hz, 60.25, 1e-6);
  EXPECT_NEAR(r.gfms[1].f_start_hz, 59.75, 1e-6);
  EXPECT_EQ(r.gfms[0].f_hz, r.gfms[1].f_hz);
  EXPECT_EQ(r.gfms[0].island, r.gfms[1].island);
}

TEST_F(physics_FeederPhysics, SynchronizerRefusesAnAngleOutsideTheWindowAllInterval) {
  // As EqualFrequenciesNeedTheSynchronizerSlip: the islands ~36 deg apart and both at
  // 60 Hz; without a speed bias the angle never comes within 20 deg in the interval.
  auto run = [&](double assist_hz) {
    Topology topo(s_);
    FeederPhysics phys = angleApart(topo, assist_hz);
    step(phys, topo, {}, {0.0, 0.0});
    auto c = phys.synchronize(topo, {"S7"}, {}, std::vector<double>(s_.pvs.size(), 0.0), {0.0, 0.0}, s_.dt_s);
    EXPECT_EQ(topo.switchClosed(sw("S7")), c.at(0).closed);
    const auto& r = step(phys, topo, {}, {0.0, 0.0});
    EXPECT_EQ(r.gfms[0].island == r.gfms[1].island, c.at(0).closed);
    return c.at(0);
  };
  const auto plain = run(0.0);
  EXPECT_FALSE(plain.closed);
  EXPECT_NE(plain.reason.find("angle difference outside"), std::string::npos) << plain.reason;
  EXPECT_NE(plain.reason.find("whole 900.0 s window"), std::string::npos) << plain.reason;
  // With the auto-synchronizer's bias it slips into the window and closes inside it.
  const auto biased = run(0.05);
  EXPECT_TRUE(biased.closed) << biased.reason;
  EXPECT_NE(biased.bias_hz, 0.0);
  EXPECT_GT(biased.t_close_s, 0.0);
  EXPECT_LE(std::abs(biased.angle_deg), s_.synchronism.angle_deg + 1e-9);
}

TEST_F(physics_FeederPhysics, MergedGfmsShareEachPhaseByRating) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  twoIslands(topo);
  ASSERT_TRUE(topo.pickUp({38, 90}).empty());
  const Meter meter{{38, {6.0, 0.0}}, {90, {1.0, 0.0}}};  // unbalanced: single-phase houses
  step(phys, topo, meter);
  ASSERT_EQ(closeWith(topo, phys, "S7"), "");
  const auto& r = step(phys, topo, meter);
  ASSERT_TRUE(r.ac_converged) << r.ac_message;
  const auto& a = r.gfms[0];
  const auto& b = r.gfms[1];
  const double share_a = s_.gfms[0].s_rated_kva / (s_.gfms[0].s_rated_kva + s_.gfms[1].s_rated_kva);
  double spread = 0;
  for (int ph = 0; ph < 3; ++ph) {
    const double total = a.p_phase_kw[ph] + b.p_phase_kw[ph];
    EXPECT_NEAR(a.p_phase_kw[ph], share_a * total, 0.02) << "phase " << ph;
    spread = std::max(spread, std::abs(total - (a.p_kw + b.p_kw) / 3.0));
  }
  EXPECT_GT(spread, 0.5);  // the phases do differ: the sharing is per phase, not balanced
  EXPECT_NEAR(a.p_phase_kw[0] + a.p_phase_kw[1] + a.p_phase_kw[2], a.p_kw, 1e-9);
}

// What the MPC's lossless flow leaves out of a GFM's output: its island's losses, the
// island's balance (output less meters, plus PV), split by rating as the output is.
TEST_F(physics_FeederPhysics, EachGfmReportsItsShareOfItsIslandsLosses) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  twoIslands(topo);
  ASSERT_TRUE(topo.pickUp({38, 50, 90}).empty());
  const Meter meter{{38, {6.0, 1.0}}, {50, {5.0, 1.0}}, {90, {7.0, 2.0}}};
  const auto& apart = step(phys, topo, meter);
  ASSERT_TRUE(apart.ac_converged) << apart.ac_message;
  // Alone: all of an island's losses on its one GFM.
  EXPECT_GT(apart.gfms[0].loss_kw, 0.0);
  EXPECT_NEAR(apart.gfms[0].loss_kw, apart.gfms[0].p_kw - 11.0, 1e-3);
  EXPECT_NEAR(apart.gfms[1].loss_kw, apart.gfms[1].p_kw - 7.0, 1e-3);
  EXPECT_NEAR(apart.gfms[0].loss_kw + apart.gfms[1].loss_kw, apart.loss_kw, 0.01);
  ASSERT_EQ(closeWith(topo, phys, "S7"), "");
  const auto& merged = step(phys, topo, meter);
  ASSERT_TRUE(merged.ac_converged) << merged.ac_message;
  const auto &a = merged.gfms[0], &b = merged.gfms[1];
  EXPECT_NEAR(a.loss_kw + b.loss_kw, a.p_kw + b.p_kw - 18.0, 1e-3);
  EXPECT_NEAR(a.loss_kw / (a.loss_kw + b.loss_kw), s_.gfms[0].s_rated_kva / (s_.gfms[0].s_rated_kva + s_.gfms[1].s_rated_kva),
              1e-9);
}

TEST_F(physics_FeederPhysics, EqualFrequenciesNeedTheSynchronizerSlip) {
  // One step with BESS1 0.001 Hz fast leaves the islands ~36 deg apart; then both run at
  // exactly 60 Hz, so the angle never drifts into the 20 deg window by itself.
  auto run = [&](double assist_hz) {
    Topology topo(s_);
    FeederPhysics phys = angleApart(topo, assist_hz);
    const auto& r = step(phys, topo, {}, {0.0, 0.0});
    EXPECT_NEAR(r.gfms[0].f_hz, r.gfms[1].f_hz, 1e-6);  // slip < 4e-4 deg/s
    return phys.syncCheck(sw("S7"), topo);
  };
  const std::string plain = run(0.0);
  EXPECT_FALSE(plain.empty());
  EXPECT_NE(plain.find("angle difference"), std::string::npos) << plain;
  EXPECT_EQ(run(0.05), "");
}

TEST_F(physics_FeederPhysics, TgTiedIslandRunsAtSixtyHertz) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  ASSERT_TRUE(topo.closeSwitches({"S5", "S2", "S1"}).empty());
  ASSERT_TRUE(topo.pickUp({38}).empty());
  const Meter meter{{38, {4.0, 1.0}}};
  const auto& r1 = step(phys, topo, meter);
  ASSERT_LT(r1.gfms[0].f_hz, 59.95);
  // The TG returns; S14 closes once BESS1 is within 0.3 Hz of it.
  topo.setTgAvailable(true);
  step(phys, topo, meter);  // the TG side gets its AC solution
  EXPECT_EQ(closeWith(topo, phys, "S14"), "");
  ASSERT_TRUE(topo.tgConnected());
  const auto& r = step(phys, topo, meter);
  ASSERT_TRUE(r.ac_converged) << r.ac_message;
  EXPECT_TRUE(r.gfms[0].tg_tied);
  EXPECT_EQ(r.gfms[0].f_hz, 60.0);
  EXPECT_EQ(r.gfms[0].f_min_hz, 60.0);
  EXPECT_NEAR(r.gfms[0].p_kw, 0.0, 0.05);  // droop at 60 Hz: the TG takes the load
  EXPECT_GT(r.tg_p_kw, 4.0);
  EXPECT_LT(r.tg_p_kw, 4.3);
  EXPECT_FALSE(r.gfms[1].tg_tied);  // BESS2 still alone
  bool has150 = false;
  for (const auto& v : r.voltages) has150 |= v.bus == "150";
  EXPECT_TRUE(has150);
  EXPECT_EQ(r.violations.total(), 0);
}

TEST_F(physics_FeederPhysics, OverloadIsCountedNotHidden) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  ASSERT_TRUE(topo.closeSwitches({"S5"}).empty());
  ASSERT_TRUE(topo.pickUp({38}).empty());
  // 12 kW on one phase of a 24.5 kVA GFM: 8.17 kVA per phase.
  const auto& r = step(phys, topo, {{38, {12.0, 2.0}}});
  ASSERT_TRUE(r.ac_converged) << r.ac_message;
  EXPECT_TRUE(r.gfms[0].over_rating);
  EXPECT_NE(r.gfms[0].rating_reason.find("BESS1"), std::string::npos) << r.gfms[0].rating_reason;
  EXPECT_EQ(r.violations.gfm_rating, 1);
  EXPECT_EQ(r.violations.rocof, 1);  // 12 kW in one step: 2.9 Hz/s
}

TEST_F(physics_FeederPhysics, PvOnThreePhasesOffsetsTheLoad) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  ASSERT_TRUE(topo.closeSwitches({"S13", "S12", "S8"}).empty());  // BESS2 to B6 (PV5 at 56, three-phase)
  ASSERT_TRUE(topo.pickUp({90}).empty());
  std::vector<double> pv(s_.pvs.size(), 0.0);
  pv[4] = 6.0;
  pv[0] = 5.0;  // PV1 is in B1, de-energized: no output
  const auto& r = phys.advance(topo, {{90, {8.0, 1.0}}}, pv, {0.0, 0.0}, s_.dt_s);
  ASSERT_TRUE(r.ac_converged) << r.ac_message;
  EXPECT_EQ(r.pv_kw[4], 6.0);
  EXPECT_EQ(r.pv_kw[0], 0.0);
  EXPECT_NEAR(r.gfms[1].p_kw, 2.0, 0.1);
  EXPECT_NEAR(r.gfms[1].f_hz, dynamics::qssFrequencyHz(r.gfms[1].p_kw, {24.5, 5, 20, 100, 0.5}), 2e-3);
}

TEST_F(physics_FeederPhysics, NonConvergenceIsReportedNotThrown) {
  FeederPhysics phys = FeederPhysics::fromScenario(s_);
  Topology topo(s_);
  ASSERT_TRUE(topo.closeSwitches({"S5"}).empty());
  ASSERT_TRUE(topo.pickUp({38}).empty());
  const auto& ok = step(phys, topo, {{38, {2.0, 0.5}}});
  ASSERT_TRUE(ok.ac_converged) << ok.ac_message;
  // 20 MW on one house: the voltage collapses, no power-flow solution exists.
  const auto& r = step(phys, topo, {{38, {20000.0, 5000.0}}});
  EXPECT_FALSE(r.ac_converged);
  EXPECT_EQ(phys.acFailures(), 1);
  EXPECT_TRUE(r.voltages.empty());
  EXPECT_NE(r.ac_message.find("AC power flow"), std::string::npos) << r.ac_message;
  // A later, sane step solves again.
  const auto& back = step(phys, topo, {{38, {2.0, 0.5}}});
  EXPECT_TRUE(back.ac_converged) << back.ac_message;
  EXPECT_FALSE(back.voltages.empty());
}

}  // namespace
}  // namespace gei::physics
