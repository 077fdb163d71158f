#include <gtest/gtest.h>

#include <sstream>

#include "common/feeder/DssParser.h"
#include "common/feeder/DssWriter.h"

using namespace gei::feeder;

// Writing and reading back gives the same electrical data.
TEST(feeder_writer, RoundTripIeee123Blackstart) {
  FeederModel a = loadDss("data/ieee123/ieee123_blackstart.dss");
  std::stringstream ss;
  writeDss(a, ss, "round trip", "");
  FeederModel b = parseDss(ss.str(), "roundtrip.dss", "data/ieee123");
  ASSERT_EQ(a.buses.size(), b.buses.size());
  ASSERT_EQ(a.lines.size(), b.lines.size());
  ASSERT_EQ(a.loads.size(), b.loads.size());
  for (size_t i = 0; i < a.lines.size(); ++i) {
    const Line& x = a.lines[i];
    const Line& y = b.lines[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.phases1, y.phases1);
    EXPECT_EQ(x.is_switch, y.is_switch);
    EXPECT_EQ(x.enabled, y.enabled);
    for (size_t k = 0; k < x.z_ohm.a.size(); ++k) {
      EXPECT_NEAR(std::abs(x.z_ohm.a[k] - y.z_ohm.a[k]), 0.0, 1e-12) << x.name;
      EXPECT_NEAR(std::abs(x.y_shunt_s.a[k] - y.y_shunt_s.a[k]), 0.0, 1e-15) << x.name;
    }
  }
  for (size_t i = 0; i < a.loads.size(); ++i) {
    EXPECT_EQ(a.loads[i].nodes, b.loads[i].nodes);
    EXPECT_DOUBLE_EQ(a.loads[i].kw, b.loads[i].kw);
    EXPECT_EQ(a.loads[i].model, b.loads[i].model);
  }
  for (size_t i = 0; i < a.buses.size(); ++i) {
    EXPECT_EQ(a.buses[i].phases, b.buses[i].phases);
    EXPECT_DOUBLE_EQ(a.buses[i].kv_base_ll, b.buses[i].kv_base_ll);
  }
}
