#pragma once
// One step as the dashboard shows it, whichever source it came from (DDS samples live, a
// run folder's CSVs in replay): the grid at the start of the step (GridState), the plan
// applied in it (ControlPlan), and what happened during it in aggregate (GridEvents).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gei::dashboard {

struct BlockView {
  std::string name;
  bool energized = false;
  int island = -1;
};

struct SwitchView {
  std::string name;
  bool closed = false;
};

struct GfmView {
  std::string name;
  double p_kw = 0, q_kvar = 0, f_hz = 60, soc = 0, energy_kwh = 0, rocof_hz_s = 0, nadir_hz = 60;
  bool tripped = false;
};

struct GridView {
  bool tg_available = false;
  bool tg_connected = false;
  std::vector<BlockView> blocks;
  std::vector<SwitchView> switches;
  std::vector<GfmView> gfms;
  std::vector<int> served_houses;  // served at the start of the step
};

struct PlanView {
  std::string policy;
  bool fallback = false;
  std::optional<double> solve_s;  // not recorded in the CSVs (wall time), so absent in replay
  double gap = 0;
  double objective = 0;
  int repairs = 0;
};

struct EventsView {
  int houses_served = 0;
  int gei_houses_served = 0;
  double restored_kwh = 0;  // so far
  int refused_commands = 0;  // so far
  std::vector<int> absent_houses;
  std::vector<std::string> events;
};

struct StepView {
  int step = 0;
  std::int64_t sim_time_s = 0;
  std::optional<GridView> grid;
  std::optional<PlanView> plan;
  std::optional<EventsView> events;
};

nlohmann::json toJson(const StepView& v);

}  // namespace gei::dashboard
