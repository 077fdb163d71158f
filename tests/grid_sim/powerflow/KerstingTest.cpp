#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include "common/feeder/DssParser.h"
#include "common/feeder/TapTable.h"
#include "grid_sim/powerflow/PowerFlowNetwork.h"

using namespace gei;

namespace {
struct Ref {
  std::string bus;
  int phase;
  double v_pu, angle_deg;
};

std::vector<Ref> readReference(const std::string& path) {
  std::ifstream in(path);
  std::vector<Ref> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("bus,", 0) == 0) continue;
    std::stringstream ss(line);
    Ref r;
    std::string f;
    std::getline(ss, r.bus, ',');
    std::getline(ss, f, ',');
    r.phase = std::stoi(f);
    std::getline(ss, f, ',');
    r.v_pu = std::stod(f);
    std::getline(ss, f, ',');
    r.angle_deg = std::stod(f);
    out.push_back(r);
  }
  return out;
}
}  // namespace

// IEEE 123 on Kersting's taps against his published profile (source named in
// tests/data/feeder/kersting_ieee123_voltages.csv).
TEST(powerflow_kersting, MatchesPublishedSolution) {
  feeder::FeederModel m = feeder::loadDss("data/ieee123/ieee123.dss");
  feeder::applyTaps(m, feeder::readTapsCsv("data/ieee123/kersting_taps.csv"), "kersting_taps.csv");
  powerflow::PowerFlowNetwork net(std::move(m));
  auto r = net.solve();
  ASSERT_TRUE(r.converged()) << r.message;
  auto ref = readReference("tests/data/feeder/kersting_ieee123_voltages.csv");
  ASSERT_EQ(ref.size(), 274u);
  double worst_v = 0, worst_a = 0;
  std::string at_v, at_a;
  for (const auto& x : ref) {
    auto v = r.voltage(x.bus, x.phase);
    ASSERT_TRUE(v.has_value()) << x.bus << "." << x.phase;
    double dv = std::abs(std::abs(*v) - x.v_pu);
    double da = std::remainder(std::arg(*v) * 180 / std::numbers::pi - x.angle_deg, 360.0);
    if (dv > worst_v) worst_v = dv, at_v = x.bus + "." + std::to_string(x.phase);
    if (std::abs(da) > worst_a) worst_a = std::abs(da), at_a = x.bus + "." + std::to_string(x.phase);
    EXPECT_LE(dv, 0.002) << x.bus << "." << x.phase;
    EXPECT_LE(std::abs(da), 0.2) << x.bus << "." << x.phase;
  }
  std::printf("Kersting IEEE 123: %zu node-phases, worst |dV| %.5f pu at %s, worst d-angle %.3f deg at %s, %d iterations\n",
              ref.size(), worst_v, at_v.c_str(), worst_a, at_a.c_str(), r.iterations);
}
