#include "dashboard/core/RunReplay.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/core/Error.h"

namespace gei::dashboard {

namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kNeeded = {"blocks.csv", "switches.csv", "gfm.csv", "GridState.csv", "GridEvents.csv"};

// A CSV file as rows of named fields; `need` lists the columns it must have.
class CsvTable {
 public:
  CsvTable(const fs::path& file, const std::vector<std::string>& need) : file_(file.string()) {
    std::ifstream in(file);
    if (!in) throw InputError("cannot read " + file_);
    std::string line;
    if (!std::getline(in, line)) throw InputError(file_ + ": empty; expected a header line");
    const auto header = splitCsvLine(line);
    for (size_t i = 0; i < header.size(); ++i) col_[header[i]] = i;
    for (const auto& c : need)
      if (!col_.count(c)) throw InputError(locate(file_, 1, "no column '" + c + "' in the header"));
    int n = 1;
    while (std::getline(in, line)) {
      ++n;
      if (line.empty()) continue;
      auto f = splitCsvLine(line);
      if (f.size() != header.size())
        throw InputError(locate(file_, n, std::to_string(f.size()) + " fields, expected " + std::to_string(header.size())));
      rows_.push_back(std::move(f));
      lines_.push_back(n);
    }
  }
  size_t size() const { return rows_.size(); }
  const std::string& get(size_t r, const std::string& c) const { return rows_[r][col_.at(c)]; }
  int integer(size_t r, const std::string& c) const {
    try {
      size_t used = 0;
      const int v = std::stoi(get(r, c), &used);
      if (used == get(r, c).size()) return v;
    } catch (const std::exception&) {
    }
    throw InputError(locate(file_, lines_[r], c + " '" + get(r, c) + "': expected an integer"));
  }
  double number(size_t r, const std::string& c) const {
    const auto& v = get(r, c);
    if (v == "nan") return std::nan("");
    try {
      size_t used = 0;
      const double d = std::stod(v, &used);
      if (used == v.size()) return d;
    } catch (const std::exception&) {
    }
    throw InputError(locate(file_, lines_[r], c + " '" + v + "': expected a number"));
  }
  bool flag(size_t r, const std::string& c) const { return integer(r, c) != 0; }

 private:
  std::string file_;
  std::map<std::string, size_t> col_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

std::vector<int> idList(const std::string& s) {
  std::vector<int> out;
  std::istringstream in(s);
  int id = 0;
  while (in >> id) out.push_back(id);
  return out;
}

std::vector<std::string> eventList(const std::string& s) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at < s.size()) {
    const size_t end = s.find("; ", at);
    out.push_back(s.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) break;
    at = end + 2;
  }
  return out;
}
}  // namespace

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(std::move(cur));
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(std::move(cur));
  return out;
}

std::vector<std::string> missingRunFiles(const fs::path& dir) {
  std::vector<std::string> missing;
  for (const auto& f : kNeeded)
    if (!fs::is_regular_file(dir / f)) missing.push_back(f);
  return missing;
}

std::string runScenarioName(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  if (!in) return "";
  const auto j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() && j.contains("scenario") && j["scenario"].is_string() ? j["scenario"].get<std::string>() : "";
}

ReplayRun loadRun(const fs::path& dir, const scenario::Scenario& s) {
  if (!fs::is_directory(dir)) throw InputError("run folder '" + dir.string() + "' does not exist");
  if (const auto missing = missingRunFiles(dir); !missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw InputError("run folder '" + dir.string() + "' lacks " + list +
                     " (expected a folder written by grid_sim run --out, e.g. run_scenario.sh --out)");
  }
  ReplayRun run;
  run.scenario_name = runScenarioName(dir);
  std::map<int, StepView> steps;
  std::set<std::string> blocks, switches;
  for (const auto& b : s.blocks) blocks.insert(b.name);
  for (const auto& w : s.switches) switches.insert(w.name);

  const CsvTable grid(dir / "GridState.csv", {"step", "time", "tg_available", "tg_connected"});
  for (size_t r = 0; r < grid.size(); ++r) {
    const int k = grid.integer(r, "step");
    auto& v = steps[k];
    v.step = k;
    v.sim_time_s = s.stepTime(k);
    v.grid = GridView{};
    v.grid->tg_available = grid.flag(r, "tg_available");
    v.grid->tg_connected = grid.flag(r, "tg_connected");
  }
  // Rows of steps GridState.csv has not got (a run cut mid-step) are left out.
  auto gridOf = [&](int k) -> GridView* {
    auto it = steps.find(k);
    return it == steps.end() || !it->second.grid ? nullptr : &*it->second.grid;
  };
  const CsvTable bt(dir / "blocks.csv", {"step", "block", "energized", "island"});
  for (size_t r = 0; r < bt.size(); ++r) {
    if (!blocks.count(bt.get(r, "block")))
      throw InputError("blocks.csv names block '" + bt.get(r, "block") + "', which scenario '" + s.name +
                       "' has not: the run is of another scenario (pass its file with --scenario)");
    if (auto* g = gridOf(bt.integer(r, "step")))
      g->blocks.push_back({bt.get(r, "block"), bt.flag(r, "energized"), bt.integer(r, "island")});
  }
  const CsvTable st(dir / "switches.csv", {"step", "switch", "closed"});
  for (size_t r = 0; r < st.size(); ++r) {
    if (!switches.count(st.get(r, "switch")))
      throw InputError("switches.csv names switch '" + st.get(r, "switch") + "', which scenario '" + s.name +
                       "' has not: the run is of another scenario (pass its file with --scenario)");
    if (auto* g = gridOf(st.integer(r, "step"))) g->switches.push_back({st.get(r, "switch"), st.flag(r, "closed")});
  }
  // gfm.csv has no trip flag; summary.json's gfm_trips says from which step a GFM is out.
  std::map<std::string, int> tripped_after;
  if (std::ifstream in(dir / "summary.json"); in) {
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_object() && j.contains("gfm_trips") && j["gfm_trips"].is_array())
      for (const auto& t : j["gfm_trips"])
        if (t.contains("gfm") && t.contains("step")) tripped_after[t["gfm"].get<std::string>()] = t["step"].get<int>();
  }
  const CsvTable gt(dir / "gfm.csv", {"step", "gfm", "p_kw", "q_kvar", "f_hz", "soc", "energy_kwh", "rocof_hz_s", "nadir_hz"});
  for (size_t r = 0; r < gt.size(); ++r) {
    const int k = gt.integer(r, "step");
    auto* g = gridOf(k);
    if (!g) continue;
    GfmView m;
    m.name = gt.get(r, "gfm");
    m.p_kw = gt.number(r, "p_kw");
    m.q_kvar = gt.number(r, "q_kvar");
    m.f_hz = gt.number(r, "f_hz");
    m.soc = gt.number(r, "soc");
    m.energy_kwh = gt.number(r, "energy_kwh");
    m.rocof_hz_s = gt.number(r, "rocof_hz_s");
    m.nadir_hz = gt.number(r, "nadir_hz");
    const auto trip = tripped_after.find(m.name);
    m.tripped = trip != tripped_after.end() && k > trip->second;
    g->gfms.push_back(m);
  }
  // Houses served at the start of step k are those served during step k-1 (houses.csv).
  if (fs::is_regular_file(dir / "houses.csv")) {
    const CsvTable ht(dir / "houses.csv", {"step", "house", "served"});
    for (size_t r = 0; r < ht.size(); ++r)
      if (ht.flag(r, "served"))
        if (auto* g = gridOf(ht.integer(r, "step") + 1)) g->served_houses.push_back(ht.integer(r, "house"));
  }
  const CsvTable et(dir / "GridEvents.csv", {"step", "houses_served", "gei_houses_served", "restored_kwh",
                                             "refused_commands", "absent_houses", "events"});
  for (size_t r = 0; r < et.size(); ++r) {
    const int k = et.integer(r, "step");
    auto it = steps.find(k);
    if (it == steps.end()) continue;
    EventsView e;
    e.houses_served = et.integer(r, "houses_served");
    e.gei_houses_served = et.integer(r, "gei_houses_served");
    e.restored_kwh = et.number(r, "restored_kwh");
    e.refused_commands = et.integer(r, "refused_commands");
    e.absent_houses = idList(et.get(r, "absent_houses"));
    e.events = eventList(et.get(r, "events"));
    it->second.events = std::move(e);
  }
  if (fs::is_regular_file(dir / "ControlPlan.csv")) {
    const CsvTable pt(dir / "ControlPlan.csv", {"step", "policy", "fallback", "kind", "value", "value2"});
    for (size_t r = 0; r < pt.size(); ++r) {
      if (pt.get(r, "kind") != "solve") continue;
      auto it = steps.find(pt.integer(r, "step"));
      if (it == steps.end()) continue;
      PlanView p;
      p.policy = pt.get(r, "policy");
      p.fallback = pt.flag(r, "fallback");
      p.objective = pt.number(r, "value");
      p.gap = pt.number(r, "value2");
      it->second.plan = std::move(p);
    }
  }
  if (fs::is_regular_file(dir / "SimClock.csv")) {
    const CsvTable ct(dir / "SimClock.csv", {"step", "phase"});
    for (size_t r = 0; r < ct.size(); ++r) run.finished = run.finished || ct.integer(r, "phase") == 0;
  }
  // The final clock is not recorded per step; a summary.json is written once the run ends.
  run.finished = run.finished || fs::is_regular_file(dir / "summary.json");
  for (auto& [_, v] : steps) run.steps.push_back(std::move(v));
  return run;
}

}  // namespace gei::dashboard
