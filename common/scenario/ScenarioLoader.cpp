#include "common/scenario/ScenarioLoader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "common/core/Error.h"
#include "common/scenario/ScenarioKeys.h"

namespace gei::scenario {

namespace {

// Field access that names file, line and field on every error. Each mapping is a
// section of kScenarioKeys: it accepts that section's keys, and reading a key the table
// does not have is a logic_error (a key read without its documentation).
class Fields {
 public:
  Fields(const std::string& file, const YAML::Node& node, std::string path, std::string section)
      : file_(file), node_(node), path_(std::move(path)), section_(std::move(section)) {
    if (!node_.IsMap()) fail(path_, "expected a mapping");
  }

  // Every key of the mapping must be one of the section's.
  void onlyKeys() const {
    std::set<std::string_view> known;
    std::string list;
    for (const auto& k : scenarioKeys()) {
      if (k.section != section_) continue;
      known.insert(k.key);
      list += (list.empty() ? "" : ", ") + std::string(k.key);
    }
    for (const auto& kv : node_) {
      const auto key = kv.first.as<std::string>();
      if (!known.count(key)) failAt(kv.first, path_ + "." + key, "unknown key (expected one of: " + list + ")");
    }
  }

  const ScenarioKey& spec(const char* key) const { return scenarioKey(section_, key); }
  bool has(const char* key) const {
    spec(key);
    return static_cast<bool>(node_[key]);
  }
  YAML::Node node(const char* key) const {
    spec(key);
    if (!node_[key]) fail(path_ + "." + key, "missing required field");
    return node_[key];
  }
  Fields map(const char* key) const { return {file_, node(key), path_ + "." + key, key}; }

  template <class T>
  T get(const char* key) const {
    auto n = node(key);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      failAt(n, path_ + "." + key, std::string("expected ") + typeName<T>());
    }
  }
  template <class T>
  T get(const char* key, T fallback) const {
    return has(key) ? get<T>(key) : fallback;
  }
  // A number key, in the table's range; an optional one missing is the table's default.
  double number(const char* key) const {
    const auto& k = spec(key);
    const auto v = k.required ? get<double>(key) : get<double>(key, k.default_value);
    checkRange(key, v, k.min, k.max);
    return v;
  }
  std::string path(const char* key) const { return path_ + "." + key; }
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    failAt(node_, field, what);
  }
  [[noreturn]] void failAt(const YAML::Node& n, const std::string& field,
                           const std::string& what) const {
    throw InputError(locate(file_, n.Mark().line + 1, field + ": " + what));
  }

 private:
  template <class T>
  static const char* typeName() {
    if constexpr (std::is_same_v<T, std::string>) return "a string";
    else if constexpr (std::is_floating_point_v<T>) return "a number";
    else if constexpr (std::is_integral_v<T>) return "an integer";
    else return "a list";
  }
  void checkRange(const char* key, double v, double lo, double hi) const {
    if (!std::isfinite(v) || v < lo || v > hi) {
      failAt(node_[key] ? node_[key] : node_, path_ + "." + key,
             "expected a number in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(v));
    }
  }
  static std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }

  std::string file_;
  YAML::Node node_;
  std::string path_;
  std::string section_;
};

template <class F>
void forEachItem(const std::string& file, const Fields& parent, const char* key, F&& f) {
  auto list = parent.node(key);
  if (!list.IsSequence()) parent.failAt(list, parent.path(key), "expected a list");
  for (size_t i = 0; i < list.size(); ++i) {
    f(Fields(file, list[i], parent.path(key) + "[" + std::to_string(i) + "]", std::string(key) + "[]"));
  }
}

void checkPhases(const Fields& house, const std::vector<int>& phases) {
  const auto& k = house.spec("phases");
  std::string among;
  for (int p = static_cast<int>(k.min); p <= static_cast<int>(k.max); ++p)
    among += (among.empty() ? "" : ", ") + std::to_string(p);
  for (int p : phases)
    if (p < k.min || p > k.max) house.fail(house.path("phases"), "expected phases among " + among);
}

void checkHouseId(const Fields& house, int id) {
  const auto& k = house.spec("id");
  if (id < k.min || id > k.max)
    house.fail(house.path("id"), "expected an id in [" + std::to_string(static_cast<int>(k.min)) + ", " +
                                     std::to_string(static_cast<int>(k.max)) + "]");
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

Scenario loadScenario(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot open the scenario file");
  } catch (const YAML::Exception& e) {
    throw InputError(locate(path, e.mark.line + 1, "not valid YAML: " + e.msg));
  }
  Scenario s;
  s.source_file = path;
  Fields top(path, root, "scenario", "scenario");
  top.onlyKeys();
  s.name = top.get<std::string>("name");
  s.seed = top.get<std::uint64_t>("seed");
  s.start_s = parseClock(top.get<std::string>("start"), path + ": scenario.start");
  s.end_s = parseClock(top.get<std::string>("end"), path + ": scenario.end");
  s.dt_s = static_cast<int>(top.number("dt_s"));
  s.horizon = static_cast<int>(top.number("horizon"));
  s.gei_penetration_pct = top.number("gei_penetration_pct");
  const auto controller = top.get<std::string>("controller", "greedy");
  if (controller == "greedy") s.controller = ControllerKind::kGreedy;
  else if (controller == "mpc") s.controller = ControllerKind::kMpc;
  else top.fail(top.path("controller"), "expected 'greedy' or 'mpc', got '" + controller + "'");
  // Paths in the file are relative to the file itself.
  const auto here = std::filesystem::path(path).parent_path();
  auto resolve = [&](const std::string& p) {
    const std::filesystem::path fp(p);
    return (fp.is_absolute() ? fp : here / fp).lexically_normal().string();
  };
  s.feeder_file = resolve(top.get<std::string>("feeder"));
  s.profiles_dir = resolve(top.get<std::string>("profiles_dir", ".."));

  auto tg = top.map("transmission_grid");
  tg.onlyKeys();
  s.tg.bus = tg.get<std::string>("bus");
  s.tg.s_rated_kva = tg.number("s_rated_kva");
  s.tg.returns_at_s =
      parseClock(tg.get<std::string>("returns_at"), path + ": scenario.transmission_grid.returns_at");

  if (top.has("limits")) {
    auto l = top.map("limits");
    l.onlyKeys();
    s.limits.frequency_min_hz = l.number("frequency_min_hz");
    s.limits.frequency_max_hz = l.number("frequency_max_hz");
    s.limits.qss_max_deviation_hz = l.number("qss_max_deviation_hz");
    s.limits.nadir_max_deviation_hz = l.number("nadir_max_deviation_hz");
    s.limits.rocof_hz_per_s = l.number("rocof_hz_per_s");
    s.limits.voltage_min_pu = l.number("voltage_min_pu");
    s.limits.voltage_max_pu = l.number("voltage_max_pu");
  }
  if (top.has("synchronism")) {
    auto y = top.map("synchronism");
    y.onlyKeys();
    s.synchronism.frequency_hz = y.number("frequency_hz");
    s.synchronism.voltage_pct = y.number("voltage_pct");
    s.synchronism.angle_deg = y.number("angle_deg");
  }
  forEachItem(path, top, "gfms", [&](const Fields& g) {
    g.onlyKeys();
    GfmSpec x;
    x.name = g.get<std::string>("name");
    x.bus = g.get<std::string>("bus");
    x.s_rated_kva = g.number("s_rated_kva");
    x.e_max_kwh = g.number("e_max_kwh");
    x.soc_initial = g.number("soc_initial");
    x.soc_min = g.number("soc_min");
    x.inertia_h_s = g.number("inertia_h_s");
    x.damping_pu = g.number("damping_pu");
    x.droop_pu = g.number("droop_pu");
    x.governor_tau_s = g.number("governor_tau_s");
    x.v_ref_pu = g.number("v_ref_pu");
    s.gfms.push_back(x);
  });
  forEachItem(path, top, "pvs", [&](const Fields& p) {
    p.onlyKeys();
    s.pvs.push_back({p.get<std::string>("name"), p.get<std::string>("bus"), -1,
                     p.number("p_rated_kw")});
  });
  forEachItem(path, top, "switches", [&](const Fields& w) {
    w.onlyKeys();
    SwitchSpec x;
    x.name = w.get<std::string>("name");
    x.from_bus = w.get<std::string>("from");
    x.to_bus = w.get<std::string>("to");
    const auto type = w.get<std::string>("type");
    if (type == "ESW") x.type = SwitchType::kEsw;
    else if (type == "SSW") x.type = SwitchType::kSsw;
    else w.fail(w.path("type"), "expected ESW or SSW, got '" + type + "'");
    s.switches.push_back(x);
  });
  forEachItem(path, top, "blocks", [&](const Fields& b) {
    b.onlyKeys();
    s.blocks.push_back({b.get<std::string>("name"), b.get<std::vector<std::string>>("buses")});
  });
  forEachItem(path, top, "houses", [&](const Fields& h) {
    h.onlyKeys();
    HouseSpec x;
    x.id = h.get<int>("id");
    x.bus = h.get<std::string>("bus");
    x.phases = h.get<std::vector<int>>("phases");
    checkPhases(h, x.phases);
    checkHouseId(h, x.id);
    s.houses.push_back(x);
  });
  if (top.has("runtime")) {
    auto r = top.map("runtime");
    r.onlyKeys();
    s.runtime.startup_deadline_s = r.number("startup_deadline_s");
    s.runtime.phase_deadline_s = r.number("phase_deadline_s");
    s.runtime.plan_deadline_s = r.number("plan_deadline_s");
    s.runtime.pacing_s = r.number("pacing_s");
    s.runtime.restart_grace_s = r.number("restart_grace_s");
    s.runtime.join_wait_s = r.number("join_wait_s");
  }

  if (top.has("mpc")) {
    auto m = top.map("mpc");
    m.onlyKeys();
    s.mpc.time_limit_s = m.number("time_limit_s");
    s.mpc.rel_gap = m.number("rel_gap");
    s.mpc.threads = static_cast<int>(m.number("threads"));
    s.mpc.frequency_margin = m.number("frequency_margin");
    s.mpc.mismatch_base_kw = m.number("mismatch_base_kw");
    s.mpc.gei_residual_kw = m.number("gei_residual_kw");
    s.mpc.passive_error_frac = m.number("passive_error_frac");
    s.mpc.mismatch_sigmas = m.number("mismatch_sigmas");
    s.mpc.capacity_margin = m.number("capacity_margin");
    s.mpc.verify_tolerance = m.number("verify_tolerance");
  }
  if (s.controller == ControllerKind::kMpc && s.runtime.plan_deadline_s < s.mpc.time_limit_s + 5)
    top.fail(top.path("runtime"), "expected runtime.plan_deadline_s at least mpc.time_limit_s + 5 s");

  // Derived block indices.
  for (auto& w : s.switches) {
    w.block_a = s.blockOfBus(w.from_bus);
    w.block_b = s.blockOfBus(w.to_bus);
  }
  for (auto& g : s.gfms) g.block = s.blockOfBus(g.bus);
  for (auto& p : s.pvs) p.block = s.blockOfBus(p.bus);
  for (auto& h : s.houses) h.block = s.blockOfBus(h.bus);
  s.tg.block = s.blockOfBus(s.tg.bus);
  validateScenario(s);
  return s;
}

void validateScenario(const Scenario& s) {
  const auto& f = s.source_file;
  auto bad = [&](const std::string& field, const std::string& what) {
    throw InputError(locate(f, 0, field + ": " + what));
  };
  if (s.end_s <= s.start_s) bad("scenario.end", "expected a time after scenario.start");
  if ((s.end_s - s.start_s) % s.dt_s != 0)
    bad("scenario.dt_s", "expected end - start to be a whole number of steps");
  if (s.tg.returns_at_s < s.start_s)
    bad("scenario.transmission_grid.returns_at", "expected a time at or after scenario.start");
  if (s.limits.frequency_min_hz >= s.limits.frequency_max_hz)
    bad("scenario.limits.frequency_min_hz", "expected below frequency_max_hz");
  if (s.blocks.empty()) bad("scenario.blocks", "expected at least one block");
  std::map<std::string, std::string> bus_block;
  std::set<std::string> names;
  for (const auto& b : s.blocks) {
    if (!names.insert(b.name).second) bad("scenario.blocks", "block name '" + b.name + "' repeated");
    if (b.buses.empty()) bad("scenario.blocks." + b.name, "expected at least one bus");
    for (const auto& bus : b.buses) {
      auto [it, fresh] = bus_block.emplace(bus, b.name);
      if (!fresh)
        bad("scenario.blocks." + b.name,
            "bus '" + bus + "' is already in block " + it->second + " (a bus belongs to one block)");
    }
  }
  names.clear();
  for (const auto& w : s.switches) {
    if (!names.insert(w.name).second) bad("scenario.switches", "switch name '" + w.name + "' repeated");
    if (w.block_a < 0) bad("scenario.switches." + w.name + ".from", "bus '" + w.from_bus + "' is in no block");
    if (w.block_b < 0) bad("scenario.switches." + w.name + ".to", "bus '" + w.to_bus + "' is in no block");
    if (w.block_a == w.block_b)
      bad("scenario.switches." + w.name, "expected its two buses in different blocks");
  }
  if (s.gfms.empty()) bad("scenario.gfms", "expected at least one grid-forming source");
  names.clear();
  for (const auto& g : s.gfms) {
    if (!names.insert(g.name).second) bad("scenario.gfms", "name '" + g.name + "' repeated");
    if (g.block < 0) bad("scenario.gfms." + g.name + ".bus", "bus '" + g.bus + "' is in no block");
    if (g.soc_min >= g.soc_initial)
      bad("scenario.gfms." + g.name + ".soc_min", "expected below soc_initial");
  }
  for (const auto& p : s.pvs) {
    if (!names.insert(p.name).second) bad("scenario.pvs", "name '" + p.name + "' repeated");
    if (p.block < 0) bad("scenario.pvs." + p.name + ".bus", "bus '" + p.bus + "' is in no block");
  }
  if (s.tg.block < 0) bad("scenario.transmission_grid.bus", "bus '" + s.tg.bus + "' is in no block");
  if (s.houses.empty()) bad("scenario.houses", "expected at least one house");
  if (s.houses.size() > 512) bad("scenario.houses", "expected at most 512 houses (topic bound)");
  std::set<int> ids;
  for (const auto& h : s.houses) {
    if (!ids.insert(h.id).second) bad("scenario.houses", "house id " + std::to_string(h.id) + " repeated");
    if (h.block < 0)
      bad("scenario.houses[id=" + std::to_string(h.id) + "].bus", "bus '" + h.bus + "' is in no block");
    if (h.phases.empty())
      bad("scenario.houses[id=" + std::to_string(h.id) + "].phases", "expected at least one phase");
  }
}

std::vector<int> geiHouses(const Scenario& s) {
  std::vector<std::pair<std::uint64_t, int>> order;
  for (const auto& h : s.houses)
    order.emplace_back(splitmix64(s.seed * 1'000'003ULL + static_cast<std::uint64_t>(h.id)), h.id);
  std::sort(order.begin(), order.end());
  const auto n = static_cast<size_t>(std::lround(s.gei_penetration_pct / 100.0 * static_cast<double>(order.size())));
  std::vector<int> out;
  for (size_t i = 0; i < n && i < order.size(); ++i) out.push_back(order[i].second);
  std::sort(out.begin(), out.end());
  return out;
}

bool hasGei(const Scenario& s, int house_id) {
  const auto g = geiHouses(s);
  return std::binary_search(g.begin(), g.end(), house_id);
}

}  // namespace gei::scenario
