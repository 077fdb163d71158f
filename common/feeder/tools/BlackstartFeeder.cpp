#include "common/feeder/tools/BlackstartFeeder.h"

#include <algorithm>
#include <stdexcept>

namespace gei::feeder::tools {
namespace {

Line& line(FeederModel& m, const std::string& name) {
  int i = m.lineIndex(name);
  if (i < 0) throw std::runtime_error("IEEE 123 data has no line " + name);
  return m.lines[static_cast<size_t>(i)];
}

// A 3-phase switch exactly like the OpenDSS file's switches (r1=r0=1e-3 per
// unit length, length 0.001, no reactance or charging).
Line newSwitch(const std::string& name, const std::string& bus1, const std::string& bus2) {
  Line l;
  l.name = name;
  l.bus1 = bus1;
  l.bus2 = bus2;
  l.phases1 = l.phases2 = {1, 2, 3};
  l.is_switch = true;
  l.length = 0.001;
  l.units = LengthUnit::None;
  l.r_per_unit = PhaseMatrix(3);
  l.x_per_unit = PhaseMatrix(3);
  l.c_nf_per_unit = PhaseMatrix(3);
  l.z_ohm = PhaseMatrix(3);
  l.y_shunt_s = PhaseMatrix(3);
  for (int k = 0; k < 3; ++k) {
    l.r_per_unit(k, k) = 1e-3;
    l.z_ohm(k, k) = 1e-6;
  }
  l.where = {"BlackstartFeeder.cpp", 0};
  return l;
}

void rename(FeederModel& m, const std::string& from, const std::string& to) {
  Line& l = line(m, from);
  l.name = to;
  l.is_switch = true;
  m.reindex();
}

Bus newBus(const FeederModel& m, const std::string& name, const std::string& near, double dx, double dy) {
  const Bus& ref = m.bus(near);
  Bus b;
  b.name = name;
  b.phases = {1, 2, 3};
  b.kv_base_ll = ref.kv_base_ll;
  b.has_coords = ref.has_coords;
  b.x = ref.x + dx;
  b.y = ref.y + dy;
  return b;
}

}  // namespace

void correctKerstingLengths(FeederModel& m) {
  auto setLength = [&](const std::string& name, double kft) {
    Line& l = line(m, name);
    if (l.units != LengthUnit::Kft) throw std::runtime_error(name + " is not in kft");
    double scale = kft / l.length;
    l.length = kft;
    for (auto& z : l.z_ohm.a) z *= scale;
    for (auto& y : l.y_shunt_s.a) y *= scale;
  };
  setLength("l81", 0.475);
  setLength("l89", 0.225);
}

FeederModel makeBlackstartFeeder(const FeederModel& ieee123) {
  FeederModel m = ieee123;
  m.name = "ieee123_blackstart";
  // TG side: the substation regulator reg1a moves in front of bus 150 so that
  // S14 (150r, 150) is the only element between the TG and the feeder.
  m.source.bus = "sourcebus";
  Transformer& reg1 = m.transformers[static_cast<size_t>(m.transformerIndex("reg1a"))];
  reg1.windings[0].bus = "sourcebus";
  reg1.windings[1].bus = "150";
  m.buses.push_back(newBus(m, "sourcebus", "150", -100, 0));
  m.buses.push_back(newBus(m, "51r", "51", 0, -60));
  m.buses.push_back(newBus(m, "89r", "89", 60, 0));

  // Existing lines that join the switch buses become the switches.
  rename(m, "l13", "s1");    // 13-18
  rename(m, "sw3", "s2");    // 18-135
  rename(m, "l24", "s3");    // 23-25
  rename(m, "sw7", "s4");    // 151-300 (was 151-300_OPEN)
  line(m, "s4").bus2 = "300";
  rename(m, "l61", "s6");    // 60-62
  rename(m, "sw2", "s7");    // 13-152, SSW
  rename(m, "sw4", "s8");    // 60-160
  rename(m, "sw5", "s9");    // 97-197
  rename(m, "l96", "s10");   // 97-98
  rename(m, "l76", "s11");   // 76-77
  rename(m, "l86", "s12");   // 86-87
  m.lines.push_back(newSwitch("s5", "51r", "51"));
  m.lines.push_back(newSwitch("s13", "89r", "89"));
  m.lines.push_back(newSwitch("s14", "150r", "150"));
  // The normally open tie 54-94 stays open.
  Line& tie = line(m, "sw8");
  tie.bus2 = "94";
  tie.enabled = false;
  // The dummy open-point buses are gone.
  std::erase_if(m.buses, [](const Bus& b) { return b.name == "300_open" || b.name == "94_open"; });
  m.reindex();
  return m;
}

}  // namespace gei::feeder::tools
