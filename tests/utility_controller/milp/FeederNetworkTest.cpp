// The MILP network built from the project's IEEE 123 black-start feeder.
#include <gtest/gtest.h>

#include "common/feeder/DssParser.h"
#include "utility_controller/milp/BlackStartModel.h"
#include "utility_controller/milp/FeederNetwork.h"

namespace gei::milp {
namespace {

FeederRoles paperRoles() {
  FeederRoles r;
  for (int s = 1; s <= 14; ++s)
    r.switches.emplace_back("s" + std::to_string(s), (s == 7 || s == 14) ? SwitchKind::Ssw : SwitchKind::Esw);
  r.gfm_buses = {"51r", "89r"};
  r.tg_bus = "sourcebus";
  return r;
}

TEST(milp_feeder, Ieee123BlackstartNetwork) {
  const auto fm = feeder::loadDss("data/ieee123/ieee123_blackstart.dss");
  const auto ld = lindist::buildLinDistModel(fm);
  std::vector<std::string> names;
  for (const auto& [n, k] : paperRoles().switches) names.push_back(n);
  const auto blocks = feeder::computeBusBlocks(fm, names);
  BlackStartInput in;
  in.network = networkFromLinDist(ld, blocks, paperRoles());
  EXPECT_EQ(in.network.blocks.size(), 14u);  // 11 + {51r} + {89r} + TG side
  EXPECT_EQ(in.network.switches.size(), 14u);
  int switch_lines = 0;
  for (const auto& l : in.network.lines) switch_lines += l.switch_index >= 0 ? 1 : 0;
  EXPECT_EQ(switch_lines, 14);
  // A minimal input around it must validate (blocks radial, switch ends right).
  in.horizon.n = 2;
  for (const char* bus : {"51r", "89r"}) {
    Gfm g;
    g.name = bus;
    g.bus = ld.busIndex(bus);
    g.s_rated_kva = 24.5;
    in.gfms.push_back(g);
  }
  in.tg.bus = ld.busIndex("sourcebus");
  in.tg.s_rated_kva = 5000.0;
  in.tg.available = {false, true};
  const auto problems = validate(in);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_NO_THROW(buildBlackStartModel(in));
}

}  // namespace
}  // namespace gei::milp
