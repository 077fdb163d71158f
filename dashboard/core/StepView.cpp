#include "dashboard/core/StepView.h"

#include "common/core/SimTime.h"

namespace gei::dashboard {

nlohmann::json toJson(const StepView& v) {
  using nlohmann::json;
  json j = {{"step", v.step}, {"sim_time_s", v.sim_time_s}, {"time", formatClock(v.sim_time_s)}};
  if (v.grid) {
    const auto& g = *v.grid;
    json blocks = json::array(), switches = json::array(), gfms = json::array();
    for (const auto& b : g.blocks) blocks.push_back({{"name", b.name}, {"energized", b.energized}, {"island", b.island}});
    for (const auto& w : g.switches) switches.push_back({{"name", w.name}, {"closed", w.closed}});
    for (const auto& m : g.gfms)
      gfms.push_back({{"name", m.name}, {"p_kw", m.p_kw}, {"q_kvar", m.q_kvar}, {"f_hz", m.f_hz}, {"soc", m.soc},
                      {"energy_kwh", m.energy_kwh}, {"rocof_hz_s", m.rocof_hz_s}, {"nadir_hz", m.nadir_hz},
                      {"tripped", m.tripped}});
    j["grid"] = {{"tg_available", g.tg_available}, {"tg_connected", g.tg_connected}, {"blocks", blocks},
                 {"switches", switches}, {"gfms", gfms}, {"served_houses", g.served_houses}};
  } else {
    j["grid"] = nullptr;
  }
  if (v.plan) {
    const auto& p = *v.plan;
    j["plan"] = {{"policy", p.policy}, {"fallback", p.fallback},
                 {"solve_s", p.solve_s ? json(*p.solve_s) : json(nullptr)}, {"gap", p.gap},
                 {"objective", p.objective}, {"repairs", p.repairs}};
  } else {
    j["plan"] = nullptr;
  }
  if (v.events) {
    const auto& e = *v.events;
    j["events"] = {{"houses_served", e.houses_served}, {"gei_houses_served", e.gei_houses_served},
                   {"restored_kwh", e.restored_kwh}, {"refused_commands", e.refused_commands},
                   {"absent_houses", e.absent_houses}, {"list", e.events}};
  } else {
    j["events"] = nullptr;
  }
  return j;
}

}  // namespace gei::dashboard
