#include "dashboard/core/FeederLayout.h"

#include "common/core/Error.h"
#include "common/core/SimTime.h"
#include "common/scenario/ScenarioLoader.h"

namespace gei::dashboard {

namespace {
using nlohmann::json;

struct Point {
  double x = 0, y = 0;
};

// The coordinates of a bus the scenario names (buses are case-insensitive in OpenDSS).
Point placeOf(const feeder::FeederModel& f, const std::string& bus, const std::string& what) {
  const int i = f.busIndex(feeder::toLower(bus));
  if (i < 0 || !f.buses[static_cast<size_t>(i)].has_coords)
    throw InputError(what + ": bus '" + bus + "' has no coordinates in the feeder's Buscoords file");
  const auto& b = f.buses[static_cast<size_t>(i)];
  return {b.x, b.y};
}

std::string blockName(const scenario::Scenario& s, int b) {
  return b >= 0 ? s.blocks[static_cast<size_t>(b)].name : std::string();
}
}  // namespace

json feederLayout(const scenario::Scenario& s, const feeder::FeederModel& f) {
  json buses = json::array(), lines = json::array();
  for (const auto& b : f.buses) {
    if (!b.has_coords) continue;
    buses.push_back({{"name", b.name}, {"x", b.x}, {"y", b.y}, {"block", blockName(s, s.blockOfBus(b.name))}});
  }
  // A segment belongs to a block when both its ends do; one between blocks is a switch.
  auto segment = [&](const std::string& a, const std::string& b) {
    const int ia = f.busIndex(a), ib = f.busIndex(b);
    if (ia < 0 || ib < 0) return;
    const auto &ba = f.buses[static_cast<size_t>(ia)], &bb = f.buses[static_cast<size_t>(ib)];
    if (!ba.has_coords || !bb.has_coords) return;
    const int blk_a = s.blockOfBus(ba.name), blk_b = s.blockOfBus(bb.name);
    lines.push_back({{"x1", ba.x}, {"y1", ba.y}, {"x2", bb.x}, {"y2", bb.y},
                     {"block", blk_a == blk_b ? blockName(s, blk_a) : std::string()}});
  };
  for (const auto& l : f.lines)
    if (l.enabled) segment(l.bus1, l.bus2);
  for (const auto& t : f.transformers)
    if (t.enabled && t.windings.size() == 2) segment(t.windings[0].bus, t.windings[1].bus);

  json switches = json::array();
  for (const auto& w : s.switches) {
    const auto a = placeOf(f, w.from_bus, "switch " + w.name), b = placeOf(f, w.to_bus, "switch " + w.name);
    switches.push_back({{"name", w.name}, {"type", w.type == scenario::SwitchType::kSsw ? "SSW" : "ESW"},
                        {"from", w.from_bus}, {"to", w.to_bus}, {"block_a", blockName(s, w.block_a)},
                        {"block_b", blockName(s, w.block_b)}, {"x1", a.x}, {"y1", a.y}, {"x2", b.x}, {"y2", b.y}});
  }
  json gfms = json::array(), pvs = json::array(), houses = json::array();
  for (const auto& g : s.gfms) {
    const auto p = placeOf(f, g.bus, "GFM " + g.name);
    gfms.push_back({{"name", g.name}, {"bus", g.bus}, {"block", blockName(s, g.block)}, {"x", p.x}, {"y", p.y},
                    {"s_rated_kva", g.s_rated_kva}, {"e_max_kwh", g.e_max_kwh}, {"soc_min", g.soc_min}});
  }
  for (const auto& pv : s.pvs) {
    const auto p = placeOf(f, pv.bus, "PV " + pv.name);
    pvs.push_back({{"name", pv.name}, {"bus", pv.bus}, {"x", p.x}, {"y", p.y}, {"p_rated_kw", pv.p_rated_kw}});
  }
  const auto gei = scenario::geiHouses(s);
  for (const auto& h : s.houses) {
    const auto p = placeOf(f, h.bus, "house " + std::to_string(h.id));
    houses.push_back({{"id", h.id}, {"bus", h.bus}, {"x", p.x}, {"y", p.y},
                      {"gei", std::find(gei.begin(), gei.end(), h.id) != gei.end()}});
  }
  const auto tg = placeOf(f, s.tg.bus, "transmission grid");
  json blocks = json::array();
  for (const auto& b : s.blocks) blocks.push_back(b.name);
  const auto& lim = s.limits;
  return {{"scenario", s.name},
          {"start", formatClock(s.start_s)},
          {"end", formatClock(s.end_s)},
          {"dt_s", s.dt_s},
          {"total_steps", s.steps()},
          {"blocks", blocks},
          {"buses", buses},
          {"lines", lines},
          {"switches", switches},
          {"gfms", gfms},
          {"pvs", pvs},
          {"houses", houses},
          {"tg", {{"bus", s.tg.bus}, {"block", blockName(s, s.tg.block)}, {"x", tg.x}, {"y", tg.y},
                  {"s_rated_kva", s.tg.s_rated_kva}, {"returns_at", formatClock(s.tg.returns_at_s)}}},
          {"limits", {{"frequency_min_hz", lim.frequency_min_hz}, {"frequency_max_hz", lim.frequency_max_hz},
                      {"nadir_max_deviation_hz", lim.nadir_max_deviation_hz}, {"rocof_hz_per_s", lim.rocof_hz_per_s},
                      {"qss_max_deviation_hz", lim.qss_max_deviation_hz}}}};
}

}  // namespace gei::dashboard
