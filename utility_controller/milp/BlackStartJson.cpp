#include "utility_controller/milp/BlackStartJson.h"

#include <fstream>
#include <initializer_list>
#include <unordered_map>

#include "common/core/Error.h"

namespace gei::milp {

using nlohmann::json;

namespace {

std::string phasesToString(const PhaseSet& p) {
  std::string s;
  for (int i = 0; i < 3; ++i)
    if (p[i]) s += static_cast<char>('a' + i);
  return s;
}

// Strict field access with the path of every value for error messages.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw InputError(locate(file_, 0, path + ": " + what));
  }
  const json& object(const json& j, const std::string& path, std::initializer_list<const char*> keys) const {
    if (!j.is_object()) fail(path, "expected an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool known = false;
      for (const char* k : keys) known = known || it.key() == k;
      if (!known) fail(path + "." + it.key(), "unknown key");
    }
    return j;
  }
  const json& at(const json& o, const char* key, const std::string& path) const {
    const auto it = o.find(key);
    if (it == o.end()) fail(path + "." + key, "missing");
    return *it;
  }
  bool has(const json& o, const char* key) const { return o.find(key) != o.end(); }
  double number(const json& o, const char* key, const std::string& path) const {
    const auto& v = at(o, key, path);
    if (!v.is_number()) fail(path + "." + key, "expected a number");
    return v.get<double>();
  }
  double number(const json& o, const char* key, const std::string& path, double dflt) const {
    return has(o, key) ? number(o, key, path) : dflt;
  }
  long long integer(const json& o, const char* key, const std::string& path) const {
    const auto& v = at(o, key, path);
    if (!v.is_number_integer()) fail(path + "." + key, "expected an integer");
    return v.get<long long>();
  }
  bool boolean(const json& o, const char* key, const std::string& path) const {
    const auto& v = at(o, key, path);
    if (!v.is_boolean()) fail(path + "." + key, "expected true or false");
    return v.get<bool>();
  }
  bool boolean(const json& o, const char* key, const std::string& path, bool dflt) const {
    return has(o, key) ? boolean(o, key, path) : dflt;
  }
  std::string string(const json& o, const char* key, const std::string& path) const {
    const auto& v = at(o, key, path);
    if (!v.is_string()) fail(path + "." + key, "expected a string");
    return v.get<std::string>();
  }
  const json& array(const json& o, const char* key, const std::string& path) const {
    const auto& v = at(o, key, path);
    if (!v.is_array()) fail(path + "." + key, "expected an array");
    return v;
  }
  std::vector<double> numbers(const json& o, const char* key, const std::string& path) const {
    std::vector<double> out;
    for (const auto& v : array(o, key, path)) {
      if (!v.is_number()) fail(path + "." + key, "expected an array of numbers");
      out.push_back(v.get<double>());
    }
    return out;
  }
  std::vector<bool> booleans(const json& o, const char* key, const std::string& path) const {
    std::vector<bool> out;
    for (const auto& v : array(o, key, path)) {
      if (!v.is_boolean()) fail(path + "." + key, "expected an array of true/false");
      out.push_back(v.get<bool>());
    }
    return out;
  }
  PhaseSet phases(const json& o, const char* key, const std::string& path) const {
    const std::string s = string(o, key, path);
    PhaseSet p{};
    for (char c : s) {
      if (c < 'a' || c > 'c' || p[c - 'a']) fail(path + "." + key, "expected phases like \"abc\", \"a\", \"bc\"");
      p[c - 'a'] = true;
    }
    if (s.empty()) fail(path + "." + key, "expected at least one phase");
    return p;
  }
  Matrix3 matrix(const json& o, const char* key, const std::string& path) const {
    const auto& a = array(o, key, path);
    Matrix3 m{};
    if (a.size() != 3) fail(path + "." + key, "expected a 3x3 array of numbers");
    for (int r = 0; r < 3; ++r) {
      if (!a[r].is_array() || a[r].size() != 3) fail(path + "." + key, "expected a 3x3 array of numbers");
      for (int c = 0; c < 3; ++c) {
        if (!a[r][c].is_number()) fail(path + "." + key, "expected a 3x3 array of numbers");
        m[r][c] = a[r][c].get<double>();
      }
    }
    return m;
  }
  int index(const std::unordered_map<std::string, int>& names, const json& o, const char* key,
            const std::string& path, const char* what) const {
    const std::string s = string(o, key, path);
    const auto it = names.find(s);
    if (it == names.end()) fail(path + "." + key, std::string("no ") + what + " named \"" + s + "\"");
    return it->second;
  }

 private:
  std::string file_;
};

template <class T, class F>
std::unordered_map<std::string, int> namesOf(const std::vector<T>& v, F name) {
  std::unordered_map<std::string, int> m;
  for (std::size_t i = 0; i < v.size(); ++i) m[name(v[i])] = static_cast<int>(i);
  return m;
}

json matrixJson(const Matrix3& m) {
  json a = json::array();
  for (const auto& r : m) a.push_back(json{r[0], r[1], r[2]});
  return a;
}

json readFile(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(locate(path, 0, "cannot open the file"));
  try {
    return json::parse(f);
  } catch (const json::parse_error& e) {
    throw InputError(locate(path, 0, std::string("not valid JSON: ") + e.what()));
  }
}

void writeFile(const std::string& path, const json& j) {
  std::ofstream f(path);
  if (!f) throw InputError(locate(path, 0, "cannot write the file"));
  f << j.dump(1) << "\n";
  if (!f) throw InputError(locate(path, 0, "write failed"));
}

}  // namespace

json snapshotToJson(const BlackStartInput& in) {
  const auto& net = in.network;
  json j;
  j["horizon"] = {{"n", in.horizon.n}, {"dt_s", in.horizon.dt_s}, {"t0_s", in.horizon.t0_s}};
  json blocks = json::array();
  for (const auto& b : net.blocks)
    blocks.push_back({{"name", b.name}, {"energized_now", b.energized_now}, {"island_now", b.island_now}});
  json buses = json::array();
  for (const auto& b : net.buses)
    buses.push_back({{"name", b.name}, {"phases", phasesToString(b.phases)}, {"block", net.blocks[b.block].name},
                     {"is_gfm_bus", b.is_gfm_bus}, {"is_tg_bus", b.is_tg_bus}});
  json switches = json::array();
  for (const auto& s : net.switches)
    switches.push_back({{"name", s.name}, {"kind", s.kind == SwitchKind::Esw ? "ESW" : "SSW"},
                        {"block_a", net.blocks[s.block_a].name}, {"block_b", net.blocks[s.block_b].name},
                        {"closed_now", s.closed_now}});
  json lines = json::array();
  for (const auto& l : net.lines) {
    json o = {{"name", l.name}, {"from", net.buses[l.from].name}, {"to", net.buses[l.to].name},
              {"phases", phasesToString(l.phases)}, {"rbar_ohm", matrixJson(l.rbar_ohm)},
              {"xbar_ohm", matrixJson(l.xbar_ohm)}, {"rating_kva", l.rating_kva}};
    if (l.switch_index >= 0) o["switch"] = net.switches[l.switch_index].name;
    if (l.v_ratio != std::array<double, 3>{1.0, 1.0, 1.0}) o["v_ratio"] = l.v_ratio;
    if (l.z_base_ohm > 0) o["z_base_ohm"] = l.z_base_ohm;
    lines.push_back(o);
  }
  j["network"] = {{"base_kv_ll", net.base_kv_ll}, {"base_kva", net.base_kva}, {"blocks", blocks},
                  {"buses", buses}, {"switches", switches}, {"lines", lines}};
  json gfms = json::array();
  for (const auto& g : in.gfms)
    gfms.push_back({{"name", g.name}, {"bus", net.buses[g.bus].name}, {"s_rated_kva", g.s_rated_kva},
                    {"e_max_kwh", g.e_max_kwh}, {"e_now_kwh", g.e_now_kwh}, {"e_min_kwh", g.e_min_kwh},
                    {"h_s", g.h_s}, {"damping_pu", g.damping_pu}, {"droop_pu", g.droop_pu},
                    {"governor_tau_s", g.governor_tau_s}, {"gamma", g.gamma},
                    {"first_step_scale", g.first_step_scale}, {"step_mismatch_kw", g.step_mismatch_kw},
                    {"f_nom_hz", g.f_nom_hz}, {"v_ref_pu", g.v_ref_pu},
                    {"rocof_max_hz_per_s", g.rocof_max_hz_per_s}, {"nadir_max_dev_hz", g.nadir_max_dev_hz},
                    {"qss_max_dev_hz", g.qss_max_dev_hz}, {"syn_min_hz", g.syn_min_hz},
                    {"syn_max_hz", g.syn_max_hz}, {"p_now_kw", g.p_now_kw}, {"f_now_hz", g.f_now_hz},
                    {"f_min_hz", g.f_min_hz}, {"f_max_hz", g.f_max_hz}, {"shift_now_hz", g.shift_now_hz}});
  j["gfms"] = gfms;
  json pvs = json::array();
  for (const auto& p : in.pvs)
    pvs.push_back({{"name", p.name}, {"bus", net.buses[p.bus].name}, {"phases", phasesToString(p.phases)},
                   {"forecast_kw", p.forecast_kw}});
  j["pvs"] = pvs;
  json houses = json::array();
  for (const auto& h : in.houses) {
    json o = {{"id", h.id}, {"bus", net.buses[h.bus].name}, {"phases", phasesToString(h.phases)},
              {"has_gei", h.has_gei}, {"kvar_per_kw", h.kvar_per_kw}};
    if (h.has_gei) {
      o["lower_kw"] = h.lower_kw;
      o["upper_kw"] = h.upper_kw;
    } else {
      o["forecast_kw"] = h.forecast_kw;
      o["picked_up_now"] = h.picked_up_now;
    }
    houses.push_back(o);
  }
  j["houses"] = houses;
  if (in.tg.bus >= 0)
    j["tg"] = {{"bus", net.buses[in.tg.bus].name}, {"s_rated_kva", in.tg.s_rated_kva},
               {"available", in.tg.available}};
  const auto& o = in.options;
  j["options"] = {{"time_limit_s", o.time_limit_s}, {"rel_gap", o.rel_gap}, {"threads", o.threads},
                  {"eps_flow_kw", o.eps_flow_kw}, {"eps_f_hz", o.eps_f_hz},
                  {"shed_penalty", o.shed_penalty}, {"polygon_sides", o.polygon_sides}, {"block_first", o.block_first},
                  {"accept_gap", o.accept_gap}, {"min_full_milp_s", o.min_full_milp_s}, {"bound_time_s", o.bound_time_s},
                  {"capacity_fraction", o.capacity_fraction},
                  {"block_weight_kwh", o.block_weight_kwh},
                  {"state_tolerance", o.state_tolerance},
                  {"sync_before_pickup_first", o.sync_before_pickup_first},
                  {"no_sync_first", o.no_sync_first}};
  return j;
}

BlackStartInput snapshotFromJson(const json& j, const std::string& file) {
  const Reader r(file);
  BlackStartInput in;
  r.object(j, "snapshot", {"horizon", "network", "gfms", "pvs", "houses", "tg", "options"});
  const auto& h = r.object(r.at(j, "horizon", "snapshot"), "horizon", {"n", "dt_s", "t0_s"});
  in.horizon.n = static_cast<int>(r.integer(h, "n", "horizon"));
  in.horizon.dt_s = r.integer(h, "dt_s", "horizon");
  in.horizon.t0_s = r.integer(h, "t0_s", "horizon");
  const auto& nj = r.object(r.at(j, "network", "snapshot"), "network",
                            {"base_kv_ll", "base_kva", "blocks", "buses", "switches", "lines"});
  auto& net = in.network;
  net.base_kv_ll = r.number(nj, "base_kv_ll", "network");
  net.base_kva = r.number(nj, "base_kva", "network");
  const auto& bl = r.array(nj, "blocks", "network");
  for (std::size_t i = 0; i < bl.size(); ++i) {
    const std::string p = "network.blocks[" + std::to_string(i) + "]";
    r.object(bl[i], p, {"name", "energized_now", "island_now"});
    net.blocks.push_back(Block{r.string(bl[i], "name", p), r.boolean(bl[i], "energized_now", p),
                               static_cast<int>(r.integer(bl[i], "island_now", p))});
  }
  const auto block_names = namesOf(net.blocks, [](const Block& b) { return b.name; });
  const auto& bu = r.array(nj, "buses", "network");
  for (std::size_t i = 0; i < bu.size(); ++i) {
    const std::string p = "network.buses[" + std::to_string(i) + "]";
    r.object(bu[i], p, {"name", "phases", "block", "is_gfm_bus", "is_tg_bus"});
    net.buses.push_back(Bus{r.string(bu[i], "name", p), r.phases(bu[i], "phases", p),
                            r.index(block_names, bu[i], "block", p, "block"),
                            r.boolean(bu[i], "is_gfm_bus", p, false), r.boolean(bu[i], "is_tg_bus", p, false)});
  }
  const auto bus_names = namesOf(net.buses, [](const Bus& b) { return b.name; });
  const auto& sw = r.array(nj, "switches", "network");
  for (std::size_t i = 0; i < sw.size(); ++i) {
    const std::string p = "network.switches[" + std::to_string(i) + "]";
    r.object(sw[i], p, {"name", "kind", "block_a", "block_b", "closed_now"});
    Switch s;
    s.name = r.string(sw[i], "name", p);
    const std::string kind = r.string(sw[i], "kind", p);
    if (kind != "ESW" && kind != "SSW") r.fail(p + ".kind", "expected \"ESW\" or \"SSW\"");
    s.kind = kind == "ESW" ? SwitchKind::Esw : SwitchKind::Ssw;
    s.block_a = r.index(block_names, sw[i], "block_a", p, "block");
    s.block_b = r.index(block_names, sw[i], "block_b", p, "block");
    s.closed_now = r.boolean(sw[i], "closed_now", p);
    net.switches.push_back(s);
  }
  const auto switch_names = namesOf(net.switches, [](const Switch& s) { return s.name; });
  const auto& li = r.array(nj, "lines", "network");
  for (std::size_t i = 0; i < li.size(); ++i) {
    const std::string p = "network.lines[" + std::to_string(i) + "]";
    r.object(li[i], p, {"name", "from", "to", "phases", "rbar_ohm", "xbar_ohm", "rating_kva", "switch", "v_ratio",
                        "z_base_ohm"});
    Line l;
    l.name = r.string(li[i], "name", p);
    l.from = r.index(bus_names, li[i], "from", p, "bus");
    l.to = r.index(bus_names, li[i], "to", p, "bus");
    l.phases = r.phases(li[i], "phases", p);
    l.rbar_ohm = r.matrix(li[i], "rbar_ohm", p);
    l.xbar_ohm = r.matrix(li[i], "xbar_ohm", p);
    l.rating_kva = r.number(li[i], "rating_kva", p);
    l.switch_index = r.has(li[i], "switch") ? r.index(switch_names, li[i], "switch", p, "switch") : -1;
    if (r.has(li[i], "v_ratio")) {
      const auto v = r.numbers(li[i], "v_ratio", p);
      if (v.size() != 3) r.fail(p + ".v_ratio", "expected 3 numbers");
      l.v_ratio = {v[0], v[1], v[2]};
    }
    l.z_base_ohm = r.number(li[i], "z_base_ohm", p, 0.0);
    net.lines.push_back(l);
  }
  const auto& gj = r.array(j, "gfms", "snapshot");
  for (std::size_t i = 0; i < gj.size(); ++i) {
    const std::string p = "gfms[" + std::to_string(i) + "]";
    const auto& o = r.object(gj[i], p, {"name", "bus", "s_rated_kva", "e_max_kwh", "e_now_kwh", "e_min_kwh", "h_s",
                                        "damping_pu", "droop_pu", "governor_tau_s", "gamma", "first_step_scale", "step_mismatch_kw", "f_nom_hz", "v_ref_pu",
                                        "rocof_max_hz_per_s", "nadir_max_dev_hz", "qss_max_dev_hz",
                                        "syn_min_hz", "syn_max_hz", "p_now_kw", "f_now_hz", "f_min_hz",
                                        "f_max_hz", "shift_now_hz"});
    Gfm g;
    g.name = r.string(o, "name", p);
    g.bus = r.index(bus_names, o, "bus", p, "bus");
    g.s_rated_kva = r.number(o, "s_rated_kva", p);
    g.e_max_kwh = r.number(o, "e_max_kwh", p);
    g.e_now_kwh = r.number(o, "e_now_kwh", p);
    g.e_min_kwh = r.number(o, "e_min_kwh", p, 0.0);
    g.h_s = r.number(o, "h_s", p);
    g.damping_pu = r.number(o, "damping_pu", p);
    g.droop_pu = r.number(o, "droop_pu", p);
    g.governor_tau_s = r.number(o, "governor_tau_s", p, g.governor_tau_s);
    g.gamma = r.number(o, "gamma", p);
    g.first_step_scale = r.number(o, "first_step_scale", p, g.first_step_scale);
    g.step_mismatch_kw = r.number(o, "step_mismatch_kw", p, g.step_mismatch_kw);
    g.f_nom_hz = r.number(o, "f_nom_hz", p, 60.0);
    g.v_ref_pu = r.number(o, "v_ref_pu", p, 1.0);
    g.rocof_max_hz_per_s = r.number(o, "rocof_max_hz_per_s", p);
    g.nadir_max_dev_hz = r.number(o, "nadir_max_dev_hz", p);
    g.qss_max_dev_hz = r.number(o, "qss_max_dev_hz", p);
    g.syn_min_hz = r.number(o, "syn_min_hz", p);
    g.syn_max_hz = r.number(o, "syn_max_hz", p);
    g.p_now_kw = r.number(o, "p_now_kw", p);
    g.f_now_hz = r.number(o, "f_now_hz", p, g.f_nom_hz);
    g.f_min_hz = r.number(o, "f_min_hz", p, g.f_min_hz);
    g.f_max_hz = r.number(o, "f_max_hz", p, g.f_max_hz);
    g.shift_now_hz = r.number(o, "shift_now_hz", p, g.shift_now_hz);
    in.gfms.push_back(g);
  }
  const auto& pj = r.array(j, "pvs", "snapshot");
  for (std::size_t i = 0; i < pj.size(); ++i) {
    const std::string p = "pvs[" + std::to_string(i) + "]";
    const auto& o = r.object(pj[i], p, {"name", "bus", "phases", "forecast_kw"});
    in.pvs.push_back(Pv{r.string(o, "name", p), r.index(bus_names, o, "bus", p, "bus"), r.phases(o, "phases", p),
                        r.numbers(o, "forecast_kw", p)});
  }
  const auto& hj = r.array(j, "houses", "snapshot");
  for (std::size_t i = 0; i < hj.size(); ++i) {
    const std::string p = "houses[" + std::to_string(i) + "]";
    const auto& o = r.object(hj[i], p, {"id", "bus", "phases", "has_gei", "kvar_per_kw", "lower_kw",
                                        "upper_kw", "forecast_kw", "picked_up_now"});
    House hs;
    hs.id = r.string(o, "id", p);
    hs.bus = r.index(bus_names, o, "bus", p, "bus");
    hs.phases = r.phases(o, "phases", p);
    hs.has_gei = r.boolean(o, "has_gei", p);
    hs.kvar_per_kw = r.number(o, "kvar_per_kw", p, 0.0);
    if (hs.has_gei) {
      hs.lower_kw = r.numbers(o, "lower_kw", p);
      hs.upper_kw = r.numbers(o, "upper_kw", p);
    } else {
      hs.forecast_kw = r.numbers(o, "forecast_kw", p);
      hs.picked_up_now = r.boolean(o, "picked_up_now", p, false);
    }
    in.houses.push_back(hs);
  }
  if (r.has(j, "tg")) {
    const auto& o = r.object(j["tg"], "tg", {"bus", "s_rated_kva", "available"});
    in.tg.bus = r.index(bus_names, o, "bus", "tg", "bus");
    in.tg.s_rated_kva = r.number(o, "s_rated_kva", "tg");
    in.tg.available = r.booleans(o, "available", "tg");
  }
  if (r.has(j, "options")) {
    const auto& o = r.object(j["options"], "options",
                             {"time_limit_s", "rel_gap", "threads", "eps_flow_kw", "eps_f_hz",
                              "shed_penalty", "polygon_sides", "state_tolerance", "block_first", "accept_gap", "min_full_milp_s", "bound_time_s", "capacity_fraction", "block_weight_kwh", "sync_before_pickup_first",
                              "no_sync_first"});
    auto& op = in.options;
    op.time_limit_s = r.number(o, "time_limit_s", "options", op.time_limit_s);
    op.rel_gap = r.number(o, "rel_gap", "options", op.rel_gap);
    if (r.has(o, "threads")) op.threads = static_cast<int>(r.integer(o, "threads", "options"));
    op.eps_flow_kw = r.number(o, "eps_flow_kw", "options", op.eps_flow_kw);
    op.eps_f_hz = r.number(o, "eps_f_hz", "options", op.eps_f_hz);
    op.shed_penalty = r.number(o, "shed_penalty", "options", op.shed_penalty);
    if (r.has(o, "polygon_sides")) op.polygon_sides = static_cast<int>(r.integer(o, "polygon_sides", "options"));
    op.state_tolerance = r.number(o, "state_tolerance", "options", op.state_tolerance);
    op.block_first = r.boolean(o, "block_first", "options", op.block_first);
    op.accept_gap = r.number(o, "accept_gap", "options", op.accept_gap);
    op.min_full_milp_s = r.number(o, "min_full_milp_s", "options", op.min_full_milp_s);
    op.bound_time_s = r.number(o, "bound_time_s", "options", op.bound_time_s);
    op.capacity_fraction = r.number(o, "capacity_fraction", "options", op.capacity_fraction);
    op.block_weight_kwh = r.number(o, "block_weight_kwh", "options", op.block_weight_kwh);
    op.sync_before_pickup_first = r.boolean(o, "sync_before_pickup_first", "options", op.sync_before_pickup_first);
    op.no_sync_first = r.boolean(o, "no_sync_first", "options", op.no_sync_first);
  }
  if (const auto problems = validate(in); !problems.empty()) {
    std::string msg = "inconsistent snapshot:";
    for (const auto& p : problems) msg += "\n  " + p;
    throw InputError(locate(file, 0, msg));
  }
  return in;
}

BlackStartInput readSnapshot(const std::string& path) { return snapshotFromJson(readFile(path), path); }
void writeSnapshot(const std::string& path, const BlackStartInput& in) { writeFile(path, snapshotToJson(in)); }

json planToJson(const BlackStartPlan& p) {
  json j;
  j["source"] = p.source == PlanSource::Milp ? "milp" : "fallback";
  j["status"] = p.status;
  j["n"] = p.n;
  j["dt_s"] = p.dt_s;
  j["t0_s"] = p.t0_s;
  j["objective"] = p.objective;
  j["served_energy_kwh"] = p.servedEnergyKwh();
  json sw = json::array();
  for (std::size_t i = 0; i < p.switch_names.size(); ++i)
    sw.push_back({{"name", p.switch_names[i]}, {"closed", p.switch_closed[i]}});
  j["switches"] = sw;
  json bl = json::array();
  for (std::size_t i = 0; i < p.block_names.size(); ++i)
    bl.push_back({{"name", p.block_names[i]}, {"energized", p.block_energized[i]}});
  j["blocks"] = bl;
  json gf = json::array();
  for (const auto& g : p.gfms) {
    json o = {{"name", g.name}, {"f_hz", g.f_hz}, {"shift_hz", g.shift_hz}, {"rocof_hz_per_s", g.rocof_hz_per_s},
              {"nadir_dev_hz", g.nadir_dev_hz}, {"e_kwh", g.e_kwh}};
    json pp = json::object(), qq = json::object();
    for (int q = 0; q < 3; ++q)
      if (!g.p_kw[q].empty()) {
        const std::string ph(1, static_cast<char>('a' + q));
        pp[ph] = g.p_kw[q];
        qq[ph] = g.q_kvar[q];
      }
    o["p_kw"] = pp;
    o["q_kvar"] = qq;
    gf.push_back(o);
  }
  j["gfms"] = gf;
  json pv = json::array();
  for (std::size_t i = 0; i < p.pv_names.size(); ++i) pv.push_back({{"name", p.pv_names[i]}, {"p_kw", p.pv_kw[i]}});
  j["pvs"] = pv;
  json hs = json::array();
  for (const auto& h : p.houses)
    hs.push_back({{"id", h.id}, {"has_gei", h.has_gei}, {"dispatch_kw", h.dispatch_kw},
                  {"picked_up", h.picked_up}, {"shed_kw", h.shed_kw}});
  j["houses"] = hs;
  json tg = json::object();
  for (int q = 0; q < 3; ++q) tg[std::string(1, static_cast<char>('a' + q))] = p.tg_p_kw[q];
  j["tg_p_kw"] = tg;
  return j;
}

BlackStartPlan planFromJson(const json& j, const std::string& file) {
  const Reader r(file);
  BlackStartPlan p;
  r.object(j, "plan", {"source", "status", "n", "dt_s", "t0_s", "objective", "served_energy_kwh", "switches",
                       "blocks", "gfms", "pvs", "houses", "tg_p_kw"});
  const std::string src = r.string(j, "source", "plan");
  if (src != "milp" && src != "fallback") r.fail("plan.source", "expected \"milp\" or \"fallback\"");
  p.source = src == "milp" ? PlanSource::Milp : PlanSource::Fallback;
  p.status = r.string(j, "status", "plan");
  p.n = static_cast<int>(r.integer(j, "n", "plan"));
  p.dt_s = r.integer(j, "dt_s", "plan");
  p.t0_s = r.integer(j, "t0_s", "plan");
  p.objective = r.number(j, "objective", "plan");
  const auto n = static_cast<std::size_t>(p.n);
  auto sized = [&](const std::string& path, std::size_t size) {
    if (size != n) r.fail(path, "expected " + std::to_string(n) + " values");
  };
  const auto& sw = r.array(j, "switches", "plan");
  for (std::size_t i = 0; i < sw.size(); ++i) {
    const std::string path = "plan.switches[" + std::to_string(i) + "]";
    r.object(sw[i], path, {"name", "closed"});
    p.switch_names.push_back(r.string(sw[i], "name", path));
    p.switch_closed.push_back(r.booleans(sw[i], "closed", path));
    sized(path + ".closed", p.switch_closed.back().size());
  }
  const auto& bl = r.array(j, "blocks", "plan");
  for (std::size_t i = 0; i < bl.size(); ++i) {
    const std::string path = "plan.blocks[" + std::to_string(i) + "]";
    r.object(bl[i], path, {"name", "energized"});
    p.block_names.push_back(r.string(bl[i], "name", path));
    p.block_energized.push_back(r.booleans(bl[i], "energized", path));
    sized(path + ".energized", p.block_energized.back().size());
  }
  const auto& gf = r.array(j, "gfms", "plan");
  for (std::size_t i = 0; i < gf.size(); ++i) {
    const std::string path = "plan.gfms[" + std::to_string(i) + "]";
    const auto& o = r.object(gf[i], path, {"name", "f_hz", "shift_hz", "rocof_hz_per_s", "nadir_dev_hz",
                                           "e_kwh", "p_kw", "q_kvar"});
    GfmPlan g;
    g.name = r.string(o, "name", path);
    g.f_hz = r.numbers(o, "f_hz", path);
    g.shift_hz = r.numbers(o, "shift_hz", path);
    g.rocof_hz_per_s = r.numbers(o, "rocof_hz_per_s", path);
    g.nadir_dev_hz = r.numbers(o, "nadir_dev_hz", path);
    g.e_kwh = r.numbers(o, "e_kwh", path);
    for (const auto* v : {&g.f_hz, &g.shift_hz, &g.rocof_hz_per_s, &g.nadir_dev_hz, &g.e_kwh})
      sized(path, v->size());
    const auto& pp = r.object(r.at(o, "p_kw", path), path + ".p_kw", {"a", "b", "c"});
    const auto& qq = r.object(r.at(o, "q_kvar", path), path + ".q_kvar", {"a", "b", "c"});
    for (int q = 0; q < 3; ++q) {
      const std::string ph(1, static_cast<char>('a' + q));
      if (r.has(pp, ph.c_str())) g.p_kw[q] = r.numbers(pp, ph.c_str(), path + ".p_kw");
      if (r.has(qq, ph.c_str())) g.q_kvar[q] = r.numbers(qq, ph.c_str(), path + ".q_kvar");
    }
    p.gfms.push_back(std::move(g));
  }
  const auto& pv = r.array(j, "pvs", "plan");
  for (std::size_t i = 0; i < pv.size(); ++i) {
    const std::string path = "plan.pvs[" + std::to_string(i) + "]";
    r.object(pv[i], path, {"name", "p_kw"});
    p.pv_names.push_back(r.string(pv[i], "name", path));
    p.pv_kw.push_back(r.numbers(pv[i], "p_kw", path));
    sized(path + ".p_kw", p.pv_kw.back().size());
  }
  const auto& hs = r.array(j, "houses", "plan");
  for (std::size_t i = 0; i < hs.size(); ++i) {
    const std::string path = "plan.houses[" + std::to_string(i) + "]";
    const auto& o = r.object(hs[i], path, {"id", "has_gei", "dispatch_kw", "picked_up", "shed_kw"});
    HousePlan h{r.string(o, "id", path), r.boolean(o, "has_gei", path), r.numbers(o, "dispatch_kw", path),
                r.booleans(o, "picked_up", path), r.numbers(o, "shed_kw", path)};
    sized(path + ".dispatch_kw", h.dispatch_kw.size());
    sized(path + ".picked_up", h.picked_up.size());
    sized(path + ".shed_kw", h.shed_kw.size());
    p.houses.push_back(std::move(h));
  }
  const auto& tg = r.object(r.at(j, "tg_p_kw", "plan"), "plan.tg_p_kw", {"a", "b", "c"});
  for (int q = 0; q < 3; ++q) {
    const std::string ph(1, static_cast<char>('a' + q));
    p.tg_p_kw[q] = r.numbers(tg, ph.c_str(), "plan.tg_p_kw");
  }
  return p;
}

BlackStartPlan readPlan(const std::string& path) { return planFromJson(readFile(path), path); }
void writePlan(const std::string& path, const BlackStartPlan& plan) { writeFile(path, planToJson(plan)); }

}  // namespace gei::milp
