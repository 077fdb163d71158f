// Islands that run apart and are tied within one interval: the pieces against the same
// dynamics simulated in one go.
#include <gtest/gtest.h>

#include <cmath>

#include "common/dynamics/IslandSimulator.h"
#include "grid_sim/physics/IntervalIslands.h"

namespace gei::physics {
namespace {

using dynamics::GfmUnit;
using dynamics::IslandSimOptions;
using dynamics::IslandState;

GfmUnit unit(const std::string& name, double s_kva) {
  GfmUnit g;
  g.name = name;
  g.params = {s_kva, 5.0, 20.0, 40.0, 0.5};
  return g;
}

IslandPiece piece(int gfm, const GfmUnit& u, double f_hz, double demand_kw) {
  IslandPiece p;
  p.gfms = {gfm};
  p.units = {u};
  p.start.f_hz = f_hz;
  p.start.p_m_kw = {0.0};
  p.demand_kw = demand_kw;
  return p;
}

IslandSimOptions options() {
  IslandSimOptions o;
  o.dt_s = 0.005;
  return o;
}

TEST(physics_IntervalIslands, ApartUntilTheCloseThenOne) {
  const auto a = unit("A", 25), b = unit("B", 50);
  IntervalIslands islands(900, options());
  const int pa = islands.add(piece(0, a, 60.0, 5.0));
  const int pb = islands.add(piece(1, b, 60.0, 0.0));
  const int m = islands.merge(pa, pb, 120.0);
  islands.finish(m, 5.0, false);
  const auto ga = islands.gfmInterval(0), gb = islands.gfmInterval(1);
  EXPECT_EQ(ga.pieces, 2);
  // Before the close, A alone carries the step: its dip is A's alone; B never sees it.
  auto o = options();
  o.duration_s = 120.0;
  const auto alone = dynamics::simulateIsland({a}, piece(0, a, 60, 5).start, {{0.0, 5.0}}, o);
  EXPECT_NEAR(ga.f_min_hz, alone.f_min_hz, 1e-9);
  EXPECT_GT(gb.f_min_hz, alone.f_min_hz + 0.05);
  // After it, one frequency and the load shared by rating (B twice A).
  EXPECT_EQ(ga.f_end_hz, gb.f_end_hz);
  EXPECT_NEAR(gb.p_end_kw, 2.0 * ga.p_end_kw, 1e-3);
  EXPECT_NEAR(ga.p_end_kw + gb.p_end_kw, 5.0, 1e-3);
  // Energy: A's alone part plus its share of the rest.
  const auto& merged = islands.piece(m).run;
  EXPECT_NEAR(ga.energy_kwh, alone.gfms[0].energy_kwh + merged.gfms[0].energy_kwh, 1e-9);
  EXPECT_NEAR(ga.energy_kwh + gb.energy_kwh, 5.0 * 900 / 3600.0, 0.01);
}

TEST(physics_IntervalIslands, TiedAtTheStartIsOneIslandFromTheStart) {
  const auto a = unit("A", 25), b = unit("B", 25);
  IntervalIslands islands(900, options());
  const int m = islands.merge(islands.add(piece(0, a, 60.2, 4.0)), islands.add(piece(1, b, 59.8, 0.0)), 0.0);
  islands.finish(m, 4.0, false);
  auto o = options();
  o.duration_s = 900;
  IslandState s;
  s.f_hz = 60.0;  // equal inertias: the mean
  s.p_m_kw = {0.0, 0.0};
  const auto one = dynamics::simulateIsland({a, b}, s, {{0.0, 4.0}}, o);
  const auto ga = islands.gfmInterval(0);
  EXPECT_EQ(ga.pieces, 1);  // the empty piece before the tie does not count
  EXPECT_DOUBLE_EQ(ga.f_start_hz, 60.0);
  EXPECT_DOUBLE_EQ(ga.f_min_hz, one.f_min_hz);
  EXPECT_DOUBLE_EQ(ga.energy_kwh, one.gfms[0].energy_kwh);
}

TEST(physics_IntervalIslands, TrajectoryFollowsTheSimulationAndABiasMovesIt) {
  const auto a = unit("A", 25);
  IntervalIslands islands(900, options());
  const int pa = islands.add(piece(0, a, 60.0, 0.0));
  const auto still = islands.trajectory(pa, 0.01);
  ASSERT_EQ(still.t_s.size(), 90001u);
  EXPECT_NEAR(still.f_hz.back(), 60.0, 1e-9);
  EXPECT_NEAR(still.phase_deg.back(), 0.0, 1e-6);
  // A 0.05 Hz speed bias: the island settles 0.05 Hz fast and its phase runs ahead.
  const auto biased = islands.trajectory(pa, 0.01, 0.05);
  EXPECT_NEAR(biased.f_hz.back(), 60.05, 1e-6);
  EXPECT_NEAR(biased.phase_deg.back() - biased.phase_deg[45000], 360.0 * 0.05 * 450, 1.0);
  EXPECT_THROW(islands.finish(pa + 1, 0.0, false), std::exception);
}

}  // namespace
}  // namespace gei::physics
