#include "grid_sim/powerflow/PowerFlowNetwork.h"

#include <Eigen/Dense>
#include <Eigen/KLUSupport>
#include <Eigen/Sparse>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>

#include "common/core/Error.h"

namespace gei::powerflow {

using feeder::Connection;
using feeder::FeederModel;
using SpMat = Eigen::SparseMatrix<Complex, Eigen::ColMajor, int>;
using Vec = Eigen::VectorXcd;

const char* toString(PowerFlowStatus s) {
  switch (s) {
    case PowerFlowStatus::Converged: return "converged";
    case PowerFlowStatus::NotConverged: return "not converged";
    case PowerFlowStatus::Diverged: return "diverged";
    case PowerFlowStatus::SingularMatrix: return "singular matrix";
  }
  return "?";
}

std::optional<Complex> PowerFlowResult::voltage(const std::string& bus, int phase) const {
  std::string b = feeder::toLower(bus);
  for (const auto& n : nodes)
    if (n.phase == phase && n.bus == b) return n.v_pu;
  return std::nullopt;
}
const LineFlow* PowerFlowResult::line(const std::string& name) const {
  std::string n = feeder::toLower(name);
  for (const auto& l : lines)
    if (l.name == n) return &l;
  return nullptr;
}
const SourceResult* PowerFlowResult::source(const std::string& name) const {
  for (const auto& s : sources)
    if (s.name == name) return &s;
  return nullptr;
}

namespace {

Complex polar(double mag, double deg) { return std::polar(mag, deg * std::numbers::pi / 180.0); }

int root(std::vector<int>& p, int i) {
  while (p[static_cast<size_t>(i)] != i) {
    p[static_cast<size_t>(i)] = p[static_cast<size_t>(p[static_cast<size_t>(i)])];
    i = p[static_cast<size_t>(i)];
  }
  return i;
}
void unite(std::vector<int>& p, int a, int b) {
  if (a < 0 || b < 0) return;
  a = root(p, a);
  b = root(p, b);
  if (a != b) p[static_cast<size_t>(a)] = b;
}

}  // namespace

// Everything derived from the feeder and the current state; rebuilt in parts.
struct PowerFlowNetwork::Solver {
  // Nodes: one per (bus, phase).
  std::vector<std::array<int, 4>> node_of;  // [bus][phase] -> node, -1
  std::vector<int> node_bus, node_phase;
  std::vector<double> node_vbase;  // volts, line-to-neutral
  int n_nodes = 0;

  struct LineE {
    int line;
    std::vector<int> a, b;  // nodes at bus1 / bus2 per conductor
    Eigen::MatrixXcd ys, ysh_half;
  };
  struct XfUnit {
    int xf;
    int p1, p2, s1, s2;  // winding terminals (node or -1 = ground)
    Complex y;           // series admittance referred to winding 2
    double n;            // no-load voltage ratio u2/u1
    double g1, g2;       // float shunts at winding-1 / winding-2 nodes
  };
  struct LoadUnit {
    int load;
    int bus;
    int a, b;       // b = -1: wye (to ground)
    Complex s_va;   // nominal, before scaling
    double vnom;    // volts across the unit
    int model;
  };
  struct CapE {
    int cap;
    int node;
    Complex y;
  };
  std::vector<LineE> lines;
  std::vector<XfUnit> xfs;
  std::vector<LoadUnit> loads;
  std::vector<CapE> caps;

  // Topology.
  std::vector<int> eidx;           // node -> energized index, -1 if de-energized
  std::vector<int> enode;          // energized index -> node
  int n_u = 0, n_e = 0;            // unknowns first, then source nodes
  std::vector<int> src_of_enode;   // for source nodes: source index
  Vec v_src;                       // fixed voltages of source nodes (volts)
  std::vector<int> bus_island;     // -1 if not energized
  std::vector<Island> islands;
  std::vector<int> source_island;

  SpMat y_full, y_uu, y_us;
  Eigen::KLU<SpMat> klu;
  bool factored = false;
};

PowerFlowNetwork::PowerFlowNetwork(FeederModel feeder) : feeder_(std::move(feeder)), s_(std::make_unique<Solver>()) {
  const FeederModel& m = feeder_;
  Solver& s = *s_;
  s.node_of.assign(m.buses.size(), {-1, -1, -1, -1});
  for (size_t b = 0; b < m.buses.size(); ++b)
    for (int p : m.buses[b].phases) {
      s.node_of[b][static_cast<size_t>(p)] = s.n_nodes++;
      s.node_bus.push_back(static_cast<int>(b));
      s.node_phase.push_back(p);
      double kv = m.buses[b].kv_base_ll > 0 ? m.buses[b].kv_base_ll : m.source.kv_base_ll;
      s.node_vbase.push_back(kv * 1000.0 / std::sqrt(3.0));
    }
  auto node = [&](const std::string& bus, int p) {
    return p == 0 ? -1 : s.node_of[static_cast<size_t>(m.busIndex(bus))][static_cast<size_t>(p)];
  };
  for (size_t i = 0; i < m.lines.size(); ++i) {
    const auto& l = m.lines[i];
    Solver::LineE e{static_cast<int>(i), {}, {}, {}, {}};
    for (int k = 0; k < l.nphases(); ++k) {
      e.a.push_back(node(l.bus1, l.phases1[static_cast<size_t>(k)]));
      e.b.push_back(node(l.bus2, l.phases2[static_cast<size_t>(k)]));
    }
    s.lines.push_back(e);
  }
  for (size_t i = 0; i < m.loads.size(); ++i) {
    const auto& l = m.loads[i];
    int bus = m.busIndex(l.bus);
    Complex sva(l.kw * 1e3, l.kvar * 1e3);
    auto add = [&](int a, int b, Complex part, double vnom) {
      s.loads.push_back({static_cast<int>(i), bus, a, b, part, vnom, l.model});
    };
    if (l.conn == Connection::Wye) {
      double vnom = (l.nphases == 1 ? l.kv : l.kv / std::sqrt(3.0)) * 1e3;
      for (int p : l.nodes) add(node(l.bus, p), -1, sva / double(l.nphases), vnom);
    } else if (l.nphases == 1) {
      add(node(l.bus, l.nodes[0]), node(l.bus, l.nodes[1]), sva, l.kv * 1e3);
    } else {
      for (int k = 0; k < 3; ++k)
        add(node(l.bus, l.nodes[static_cast<size_t>(k)]), node(l.bus, l.nodes[static_cast<size_t>((k + 1) % 3)]),
            sva / 3.0, l.kv * 1e3);
    }
  }
  line_closed_.resize(m.lines.size());
  for (size_t i = 0; i < m.lines.size(); ++i) line_closed_[i] = m.lines[i].enabled;
  cap_on_.resize(m.capacitors.size());
  for (size_t i = 0; i < m.capacitors.size(); ++i) cap_on_[i] = m.capacitors[i].enabled;
  bus_loads_on_.assign(m.buses.size(), true);
  sources_ = {{m.source.name, m.source.bus, m.source.pu, m.source.angle_deg}};
}

PowerFlowNetwork::~PowerFlowNetwork() = default;
PowerFlowNetwork::PowerFlowNetwork(PowerFlowNetwork&&) noexcept = default;
PowerFlowNetwork& PowerFlowNetwork::operator=(PowerFlowNetwork&&) noexcept = default;

int PowerFlowNetwork::nodeOf(const std::string& bus, int phase) const {
  int b = feeder_.busIndex(bus);
  if (b < 0 || phase < 1 || phase > 3) return -1;
  return s_->node_of[static_cast<size_t>(b)][static_cast<size_t>(phase)];
}

void PowerFlowNetwork::setSwitch(const std::string& line, bool closed) {
  int i = feeder_.lineIndex(line);
  if (i < 0) throw InputError("power flow: no line or switch named '" + line + "'");
  if (line_closed_[static_cast<size_t>(i)] != closed) {
    line_closed_[static_cast<size_t>(i)] = closed;
    topology_dirty_ = true;
  }
}

bool PowerFlowNetwork::isClosed(const std::string& line) const {
  int i = feeder_.lineIndex(line);
  if (i < 0) throw InputError("power flow: no line or switch named '" + line + "'");
  return line_closed_[static_cast<size_t>(i)];
}

void PowerFlowNetwork::setSources(std::vector<VoltageSource> sources) {
  for (size_t i = 0; i < sources.size(); ++i) {
    auto& src = sources[i];
    src.bus = feeder::toLower(src.bus);
    if (feeder_.busIndex(src.bus) < 0) throw InputError("power flow: source '" + src.name + "' at unknown bus '" + src.bus + "'");
    if (!(src.v_pu > 0.0)) throw InputError("power flow: source '" + src.name + "' needs v_pu > 0");
    for (size_t j = 0; j < i; ++j)
      if (sources[j].bus == src.bus) throw InputError("power flow: two sources at bus '" + src.bus + "'");
  }
  // Only a different set of source buses changes the topology; new set points
  // (v_pu, angle) just change the fixed voltages.
  bool same_buses = sources.size() == sources_.size();
  for (size_t i = 0; same_buses && i < sources.size(); ++i) same_buses = sources[i].bus == sources_[i].bus;
  sources_ = std::move(sources);
  if (!same_buses) topology_dirty_ = true;
}

void PowerFlowNetwork::setTap(const std::string& transformer, double tap_pu) {
  int i = feeder_.transformerIndex(transformer);
  if (i < 0) throw InputError("power flow: no transformer named '" + transformer + "'");
  feeder_.transformers[static_cast<size_t>(i)].windings[1].tap_pu = tap_pu;
  values_dirty_ = true;
}

void PowerFlowNetwork::setCapacitor(const std::string& name, bool in_service) {
  std::string n = feeder::toLower(name);
  for (size_t i = 0; i < feeder_.capacitors.size(); ++i)
    if (feeder_.capacitors[i].name == n) {
      cap_on_[i] = in_service;
      values_dirty_ = true;
      return;
    }
  throw InputError("power flow: no capacitor named '" + name + "'");
}

void PowerFlowNetwork::setFeederLoadsAtBus(const std::string& bus, bool enabled) {
  int b = feeder_.busIndex(bus);
  if (b < 0) throw InputError("power flow: no bus named '" + bus + "'");
  bus_loads_on_[static_cast<size_t>(b)] = enabled;
  values_dirty_ = true;
}

void PowerFlowNetwork::setAllFeederLoads(bool enabled) {
  bus_loads_on_.assign(bus_loads_on_.size(), enabled);
  values_dirty_ = true;
}

void PowerFlowNetwork::setLoadScale(double scale) {
  if (!(scale >= 0.0)) throw InputError("power flow: load scale must be >= 0");
  load_scale_ = scale;
  values_dirty_ = true;
}

void PowerFlowNetwork::setPowerInjection(const std::string& id, const std::string& bus, int phase, double p_kw,
                                         double q_kvar) {
  int n = nodeOf(bus, phase);
  if (n < 0) throw InputError("power flow: injection '" + id + "': bus '" + bus + "' has no phase " + std::to_string(phase));
  if (!std::isfinite(p_kw) || !std::isfinite(q_kvar)) throw InputError("power flow: injection '" + id + "' is not finite");
  injections_[id] = {n, Complex(p_kw, q_kvar)};
}

void PowerFlowNetwork::setPowerInjection(const std::string& bus, int phase, double p_kw, double q_kvar) {
  setPowerInjection(feeder::toLower(bus) + "." + std::to_string(phase), bus, phase, p_kw, q_kvar);
}

void PowerFlowNetwork::removePowerInjection(const std::string& id) { injections_.erase(id); }

void PowerFlowNetwork::clearPowerInjections() { injections_.clear(); }

void PowerFlowNetwork::buildTopology() {
  Solver& s = *s_;
  const FeederModel& m = feeder_;
  // Node connectivity: closed line conductors, transformer windings, source buses.
  std::vector<int> parent(static_cast<size_t>(s.n_nodes));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<int> bparent(m.buses.size());
  std::iota(bparent.begin(), bparent.end(), 0);
  for (const auto& e : s.lines) {
    if (!line_closed_[static_cast<size_t>(e.line)]) continue;
    for (size_t k = 0; k < e.a.size(); ++k) unite(parent, e.a[k], e.b[k]);
    const auto& l = m.lines[static_cast<size_t>(e.line)];
    unite(bparent, m.busIndex(l.bus1), m.busIndex(l.bus2));
  }
  for (const auto& t : m.transformers) {
    if (!t.enabled) continue;
    std::vector<int> all;
    for (const auto& w : t.windings)
      for (int p : w.nodes) all.push_back(s.node_of[static_cast<size_t>(m.busIndex(w.bus))][static_cast<size_t>(p)]);
    for (size_t k = 1; k < all.size(); ++k) unite(parent, all[0], all[k]);
    unite(bparent, m.busIndex(t.windings[0].bus), m.busIndex(t.windings[1].bus));
  }
  std::vector<int> node_source(static_cast<size_t>(s.n_nodes), -1);
  for (size_t i = 0; i < sources_.size(); ++i) {
    int b = m.busIndex(sources_[i].bus);
    int first = -1;
    for (int p = 1; p <= 3; ++p) {
      int n = s.node_of[static_cast<size_t>(b)][static_cast<size_t>(p)];
      if (n < 0) continue;
      node_source[static_cast<size_t>(n)] = static_cast<int>(i);
      if (first < 0) first = n;
      unite(parent, first, n);
    }
  }
  std::vector<bool> comp_live(static_cast<size_t>(s.n_nodes), false);
  for (int n = 0; n < s.n_nodes; ++n)
    if (node_source[static_cast<size_t>(n)] >= 0) comp_live[static_cast<size_t>(root(parent, n))] = true;
  s.eidx.assign(static_cast<size_t>(s.n_nodes), -1);
  s.enode.clear();
  for (int n = 0; n < s.n_nodes; ++n)
    if (comp_live[static_cast<size_t>(root(parent, n))] && node_source[static_cast<size_t>(n)] < 0) {
      s.eidx[static_cast<size_t>(n)] = static_cast<int>(s.enode.size());
      s.enode.push_back(n);
    }
  s.n_u = static_cast<int>(s.enode.size());
  s.src_of_enode.assign(static_cast<size_t>(s.n_u), -1);
  for (int n = 0; n < s.n_nodes; ++n)
    if (node_source[static_cast<size_t>(n)] >= 0) {
      s.eidx[static_cast<size_t>(n)] = static_cast<int>(s.enode.size());
      s.enode.push_back(n);
      s.src_of_enode.push_back(node_source[static_cast<size_t>(n)]);
    }
  s.n_e = static_cast<int>(s.enode.size());
  // Islands at bus level: connected buses holding at least one source.
  s.bus_island.assign(m.buses.size(), -1);
  s.islands.clear();
  s.source_island.assign(sources_.size(), -1);
  std::vector<int> island_of_root(m.buses.size(), -1);
  for (size_t i = 0; i < sources_.size(); ++i) {
    int r = root(bparent, m.busIndex(sources_[i].bus));
    if (island_of_root[static_cast<size_t>(r)] < 0) {
      island_of_root[static_cast<size_t>(r)] = static_cast<int>(s.islands.size());
      s.islands.emplace_back();
    }
    s.source_island[i] = island_of_root[static_cast<size_t>(r)];
    s.islands[static_cast<size_t>(s.source_island[i])].sources.push_back(static_cast<int>(i));
  }
  for (size_t b = 0; b < m.buses.size(); ++b) {
    int isl = island_of_root[static_cast<size_t>(root(bparent, static_cast<int>(b)))];
    s.bus_island[b] = isl;
    if (isl >= 0) s.islands[static_cast<size_t>(isl)].buses.push_back(m.buses[b].name);
  }
  topology_dirty_ = false;
  values_dirty_ = true;
  s.factored = false;
  s.y_full.resize(0, 0);  // forces a new symbolic analysis
}

void PowerFlowNetwork::buildValues(bool line_charging) {
  Solver& s = *s_;
  const FeederModel& m = feeder_;
  s.xfs.clear();
  s.caps.clear();
  std::vector<Eigen::Triplet<Complex>> trip;
  auto add = [&](int i, int j, Complex v) {
    if (i < 0 || j < 0) return;
    int a = s.eidx[static_cast<size_t>(i)], b = s.eidx[static_cast<size_t>(j)];
    if (a < 0 || b < 0) return;
    trip.emplace_back(a, b, v);
  };
  // Lines: pi model.
  for (auto& e : s.lines) {
    const auto& l = m.lines[static_cast<size_t>(e.line)];
    int n = l.nphases();
    Eigen::MatrixXcd z(n, n), ysh(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        z(i, j) = l.z_ohm(i, j);
        ysh(i, j) = line_charging ? l.y_shunt_s(i, j) : Complex(0.0);
      }
    e.ys = z.inverse();
    e.ysh_half = 0.5 * ysh;
    if (!line_closed_[static_cast<size_t>(e.line)]) continue;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Complex y = e.ys(i, j), h = e.ysh_half(i, j);
        add(e.a[static_cast<size_t>(i)], e.a[static_cast<size_t>(j)], y + h);
        add(e.b[static_cast<size_t>(i)], e.b[static_cast<size_t>(j)], y + h);
        add(e.a[static_cast<size_t>(i)], e.b[static_cast<size_t>(j)], -y);
        add(e.b[static_cast<size_t>(i)], e.a[static_cast<size_t>(j)], -y);
      }
  }
  // Transformers: one two-winding unit per phase (wye: phase to ground, delta:
  // phase to next phase), ideal ratio n = u2/u1 and the series impedance on winding 2.
  for (size_t ti = 0; ti < m.transformers.size(); ++ti) {
    const auto& t = m.transformers[ti];
    if (!t.enabled) continue;
    const auto& w1 = t.windings[0];
    const auto& w2 = t.windings[1];
    int units = t.phases;
    auto unitKv = [&](const feeder::Winding& w) {
      return (t.phases == 3 && w.conn == Connection::Wye) ? w.kv / std::sqrt(3.0) : w.kv;
    };
    double v1 = unitKv(w1) * 1e3, v2 = unitKv(w2) * 1e3;
    double s_unit = w2.kva * 1e3 / units;
    Complex z = Complex(w1.r_percent + w2.r_percent, t.xhl_percent) / 100.0 * (v2 * v2 / s_unit);
    Complex y = 1.0 / z;
    double nratio = (v2 * w2.tap_pu) / (v1 * w1.tap_pu);
    auto nodeAt = [&](const feeder::Winding& w, int k) {
      return s.node_of[static_cast<size_t>(m.busIndex(w.bus))][static_cast<size_t>(w.nodes[static_cast<size_t>(k)])];
    };
    auto terminals = [&](const feeder::Winding& w, int k) -> std::pair<int, int> {
      if (w.conn == Connection::Wye) return {nodeAt(w, k), -1};
      if (t.phases == 1) return {nodeAt(w, 0), nodeAt(w, 1)};
      return {nodeAt(w, k), nodeAt(w, (k + 1) % 3)};
    };
    double g = t.ppm * 1e-6 * std::abs(y);
    for (int k = 0; k < units; ++k) {
      auto [p1, p2] = terminals(w1, k);
      auto [s1, s2] = terminals(w2, k);
      s.xfs.push_back({static_cast<int>(ti), p1, p2, s1, s2, y, nratio, g * nratio * nratio, g});
      // Winding admittance [[n^2, -n], [-n, 1]] * y on (u1, u2); u = V+ - V-.
      const int tn[4] = {p1, p2, s1, s2};
      const double sign[4] = {1, -1, 1, -1};
      const Complex yw[2][2] = {{y * nratio * nratio, -y * nratio}, {-y * nratio, y}};
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) add(tn[a], tn[b], yw[a / 2][b / 2] * sign[a] * sign[b]);
    }
    bool delta_delta = t.phases == 3 && w1.conn == Connection::Delta && w2.conn == Connection::Delta;
    if (g > 0 && delta_delta) {
      // A delta-delta bank has no zero-sequence path: tie each secondary
      // phase to its primary phase through a tiny wye-wye unit so the
      // secondary's neutral follows the primary's (as Kersting reports 610).
      for (int k = 0; k < 3; ++k) {
        int p1 = nodeAt(w1, k), s1 = nodeAt(w2, k);
        s.xfs.push_back({static_cast<int>(ti), p1, -1, s1, -1, Complex(g, 0.0), nratio, 0.0, 0.0});
        add(p1, p1, g * nratio * nratio);
        add(p1, s1, -g * nratio);
        add(s1, p1, -g * nratio);
        add(s1, s1, g);
      }
    } else if (g > 0) {
      for (int p : w1.nodes) add(s.node_of[static_cast<size_t>(m.busIndex(w1.bus))][static_cast<size_t>(p)],
                                 s.node_of[static_cast<size_t>(m.busIndex(w1.bus))][static_cast<size_t>(p)], g * nratio * nratio);
      for (int p : w2.nodes) add(s.node_of[static_cast<size_t>(m.busIndex(w2.bus))][static_cast<size_t>(p)],
                                 s.node_of[static_cast<size_t>(m.busIndex(w2.bus))][static_cast<size_t>(p)], g);
    }
  }
  // Capacitors: constant admittance from the rating.
  for (size_t ci = 0; ci < m.capacitors.size(); ++ci) {
    if (!cap_on_[ci]) continue;
    const auto& c = m.capacitors[ci];
    double vph = (c.nphases == 1 ? c.kv : c.kv / std::sqrt(3.0)) * 1e3;
    Complex y(0.0, c.kvar * 1e3 / c.nphases / (vph * vph));
    for (int p : c.nodes) {
      int n = s.node_of[static_cast<size_t>(m.busIndex(c.bus))][static_cast<size_t>(p)];
      s.caps.push_back({static_cast<int>(ci), n, y});
      add(n, n, y);
    }
  }
  // Constant-impedance loads.
  for (const auto& u : s.loads) {
    if (u.model != 2 || !bus_loads_on_[static_cast<size_t>(u.bus)] || !m.loads[static_cast<size_t>(u.load)].enabled) continue;
    Complex y = std::conj(u.s_va * load_scale_) / (u.vnom * u.vnom);
    add(u.a, u.a, y);
    add(u.b, u.b, y);
    add(u.a, u.b, -y);
    add(u.b, u.a, -y);
  }
  SpMat y(s.n_e, s.n_e);
  y.setFromTriplets(trip.begin(), trip.end());
  y.makeCompressed();
  bool same_pattern = s.y_full.rows() == y.rows() && s.y_full.nonZeros() == y.nonZeros();
  s.y_full = y;
  s.y_uu = y.topLeftCorner(s.n_u, s.n_u);
  s.y_uu.makeCompressed();
  s.y_us = y.topRightCorner(s.n_u, s.n_e - s.n_u);
  if (s.n_u > 0) {
    if (!same_pattern || !s.factored) {
      s.klu.analyzePattern(s.y_uu);
      ++symbolic_count_;
    }
    s.klu.factorize(s.y_uu);
    ++numeric_count_;
    s.factored = s.klu.info() == Eigen::Success;
  } else {
    s.factored = true;
  }
  values_dirty_ = false;
  charging_in_y_ = line_charging;
}

PowerFlowResult PowerFlowNetwork::solve(const PowerFlowOptions& opt) {
  PowerFlowResult r;
  if (topology_dirty_) buildTopology();
  if (values_dirty_ || charging_in_y_ != opt.line_charging) buildValues(opt.line_charging);
  Solver& s = *s_;
  const FeederModel& m = feeder_;
  if (!s.factored) {
    r.status = PowerFlowStatus::SingularMatrix;
    r.message = "KLU could not factor the admittance matrix (an energized part without a path to ground?)";
    return r;
  }
  const int nu = s.n_u, ne = s.n_e;
  s.v_src.resize(ne - nu);
  for (int k = nu; k < ne; ++k) {
    int n = s.enode[static_cast<size_t>(k)];
    const auto& src = sources_[static_cast<size_t>(s.src_of_enode[static_cast<size_t>(k)])];
    s.v_src[k - nu] =
        polar(src.v_pu * s.node_vbase[static_cast<size_t>(n)], src.angle_deg - 120.0 * (s.node_phase[static_cast<size_t>(n)] - 1));
  }
  auto enodeIdx = [&](int node) { return node < 0 ? -1 : s.eidx[static_cast<size_t>(node)]; };

  // Initial guess: each node at its island's first source magnitude and angle.
  Vec v(ne);
  for (int k = 0; k < nu; ++k) {
    int n = s.enode[static_cast<size_t>(k)];
    int isl = s.bus_island[static_cast<size_t>(s.node_bus[static_cast<size_t>(n)])];
    const auto& src = sources_[static_cast<size_t>(s.islands[static_cast<size_t>(isl)].sources[0])];
    v[k] = polar(src.v_pu * s.node_vbase[static_cast<size_t>(n)], src.angle_deg - 120.0 * (s.node_phase[static_cast<size_t>(n)] - 1));
  }
  v.tail(ne - nu) = s.v_src;

  // Current drawn by the voltage-dependent loads and taken from injections
  // at each energized node (amps, positive = leaving the node).
  auto loadUnitCurrent = [&](const Solver::LoadUnit& u, const Vec& vv) -> Complex {
    int a = enodeIdx(u.a), b = enodeIdx(u.b);
    Complex vu = (a >= 0 ? vv[a] : 0.0) - (b >= 0 ? vv[b] : 0.0);
    Complex sva = u.s_va * load_scale_;
    if (std::abs(vu) < 1e-9) return 0.0;
    if (u.model == 1) return std::conj(sva / vu);
    // model 5: constant current magnitude at the nominal power factor
    return std::abs(sva) / u.vnom * std::polar(1.0, std::arg(vu) - std::arg(sva));
  };
  auto activeLoad = [&](const Solver::LoadUnit& u) {
    if (u.model == 2 || !bus_loads_on_[static_cast<size_t>(u.bus)] || !m.loads[static_cast<size_t>(u.load)].enabled) return false;
    return enodeIdx(u.a) >= 0 && (u.b < 0 || enodeIdx(u.b) >= 0);
  };
  auto drawn = [&](const Vec& vv) {
    Vec i = Vec::Zero(ne);
    for (const auto& u : s.loads) {
      if (!activeLoad(u)) continue;
      Complex cur = loadUnitCurrent(u, vv);
      int a = enodeIdx(u.a), b = enodeIdx(u.b);
      if (a >= 0) i[a] += cur;
      if (b >= 0) i[b] -= cur;
    }
    for (const auto& [id, inj] : injections_) {
      int k = enodeIdx(inj.node);
      if (k >= 0 && std::abs(vv[k]) > 1e-9) i[k] -= std::conj(inj.s_kva * 1e3 / vv[k]);
    }
    return i;
  };

  const Vec ius = nu > 0 ? Vec(s.y_us * s.v_src) : Vec();
  int it = 0;
  double mismatch = 0.0;
  for (;; ++it) {
    Vec d = drawn(v);
    // KCL residual at unknown nodes: Y V + I_drawn = 0.
    Vec res = s.y_uu * v.head(nu) + ius + d.head(nu);
    mismatch = 0.0;
    for (int k = 0; k < nu; ++k) mismatch = std::max(mismatch, std::abs(v[k] * std::conj(res[k])) / 1e3);
    if (!std::isfinite(mismatch)) {
      r.status = PowerFlowStatus::Diverged;
      break;
    }
    if (mismatch <= opt.tol_mismatch_kva) {
      r.status = PowerFlowStatus::Converged;
      break;
    }
    if (it >= opt.max_iterations) {
      r.status = PowerFlowStatus::NotConverged;
      break;
    }
    Vec rhs = -d.head(nu) - ius;
    Vec vn = s.klu.solve(rhs);
    bool bad = false;
    for (int k = 0; k < nu; ++k) {
      double pu = std::abs(vn[k]) / s.node_vbase[static_cast<size_t>(s.enode[static_cast<size_t>(k)])];
      if (!std::isfinite(pu) || pu > 3.0 || pu < 0.05) bad = true;
    }
    v.head(nu) = vn;
    if (bad) {
      r.status = PowerFlowStatus::Diverged;
      ++it;
      break;
    }
  }
  r.iterations = it;
  r.max_mismatch_kva = mismatch;
  if (r.status != PowerFlowStatus::Converged) {
    r.message = std::string("power flow ") + toString(r.status) + " after " + std::to_string(it) +
                " iterations, largest mismatch " + std::to_string(mismatch) + " kVA";
    return r;
  }

  // ---- results ----
  for (int k = 0; k < ne; ++k) {
    int n = s.enode[static_cast<size_t>(k)];
    int b = s.node_bus[static_cast<size_t>(n)];
    r.nodes.push_back({m.buses[static_cast<size_t>(b)].name, s.node_phase[static_cast<size_t>(n)],
                       v[k] / s.node_vbase[static_cast<size_t>(n)], s.bus_island[static_cast<size_t>(b)]});
  }
  std::sort(r.nodes.begin(), r.nodes.end(), [&](const NodeVoltage& a, const NodeVoltage& b) {
    int ba = m.busIndex(a.bus), bb = m.busIndex(b.bus);
    return ba != bb ? ba < bb : a.phase < b.phase;
  });
  for (int n = 0; n < s.n_nodes; ++n)
    if (s.eidx[static_cast<size_t>(n)] < 0)
      r.deenergized.push_back({m.buses[static_cast<size_t>(s.node_bus[static_cast<size_t>(n)])].name, s.node_phase[static_cast<size_t>(n)]});
  r.islands = s.islands;

  Vec d = drawn(v);
  Vec inet = s.y_full * v + d;  // current leaving each node into elements and loads
  for (size_t i = 0; i < sources_.size(); ++i) {
    SourceResult sr{sources_[i].name, sources_[i].bus, s.source_island[i], {}, {}, 0.0};
    for (int k = nu; k < ne; ++k)
      if (s.src_of_enode[static_cast<size_t>(k)] == static_cast<int>(i)) {
        Complex sk = v[k] * std::conj(inet[k]) / 1e3;
        sr.phases.push_back(s.node_phase[static_cast<size_t>(s.enode[static_cast<size_t>(k)])]);
        sr.s_kva.push_back(sk);
        sr.total_kva += sk;
      }
    r.sources.push_back(sr);
  }
  auto V = [&](int node) -> Complex { int k = enodeIdx(node); return k >= 0 ? v[k] : Complex(0.0); };
  auto islandOf = [&](int node) -> Island& {
    return r.islands[static_cast<size_t>(s.bus_island[static_cast<size_t>(s.node_bus[static_cast<size_t>(node)])])];
  };
  enum Kind { kLoad, kInjection, kLoss, kShunt };
  auto book = [&](int node, Kind kind, Complex kva) {
    Island& isl = islandOf(node);
    Complex& total = kind == kLoad ? r.load_kva : kind == kInjection ? r.injection_kva : kind == kLoss ? r.loss_kva : r.shunt_kva;
    Complex& part = kind == kLoad ? isl.load_kva : kind == kInjection ? isl.injection_kva : kind == kLoss ? isl.loss_kva : isl.shunt_kva;
    total += kva;
    part += kva;
  };
  for (const auto& sr : r.sources) r.islands[static_cast<size_t>(sr.island)].source_kva += sr.total_kva;
  // Loads actually drawn.
  for (const auto& u : s.loads) {
    if (!bus_loads_on_[static_cast<size_t>(u.bus)] || !m.loads[static_cast<size_t>(u.load)].enabled) continue;
    if (enodeIdx(u.a) < 0 || (u.b >= 0 && enodeIdx(u.b) < 0)) continue;
    Complex vu = V(u.a) - V(u.b);
    Complex cur = u.model == 2 ? std::conj(u.s_va * load_scale_) / (u.vnom * u.vnom) * vu : loadUnitCurrent(u, v);
    book(u.a, kLoad, vu * std::conj(cur) / 1e3);
  }
  for (const auto& [id, inj] : injections_)
    if (enodeIdx(inj.node) >= 0) book(inj.node, kInjection, inj.s_kva);
  for (const auto& c : s.caps)
    if (enodeIdx(c.node) >= 0) book(c.node, kShunt, V(c.node) * std::conj(c.y * V(c.node)) / 1e3);
  // Lines: flows, series loss, charging.
  for (const auto& e : s.lines) {
    if (!line_closed_[static_cast<size_t>(e.line)]) continue;
    if (enodeIdx(e.a[0]) < 0) continue;
    const auto& l = m.lines[static_cast<size_t>(e.line)];
    int n = l.nphases();
    Eigen::VectorXcd va(n), vb(n);
    for (int k = 0; k < n; ++k) va[k] = V(e.a[static_cast<size_t>(k)]), vb[k] = V(e.b[static_cast<size_t>(k)]);
    Eigen::VectorXcd is = e.ys * (va - vb);
    Eigen::VectorXcd ia = is + e.ysh_half * va, ib = -is + e.ysh_half * vb;
    LineFlow f{l.name, l.phases1, {}, {}, {}};
    for (int k = 0; k < n; ++k) {
      f.s_from_kva.push_back(va[k] * std::conj(ia[k]) / 1e3);
      f.s_to_kva.push_back(vb[k] * std::conj(ib[k]) / 1e3);
      f.i_from_a.push_back(std::abs(ia[k]));
      book(e.a[0], kLoss, (va[k] - vb[k]) * std::conj(is[k]) / 1e3);
      book(e.a[0], kShunt, (va[k] * std::conj((e.ysh_half * va)[k]) + vb[k] * std::conj((e.ysh_half * vb)[k])) / 1e3);
    }
    r.lines.push_back(f);
  }
  // Transformers: loss in the series impedance, float shunts.
  for (const auto& u : s.xfs) {
    Complex u1 = V(u.p1) - V(u.p2), u2 = V(u.s1) - V(u.s2);
    Complex i2 = u.y * (u2 - u.n * u1);  // into winding 2
    int any = u.p1 >= 0 ? u.p1 : u.p2;
    if (enodeIdx(any) >= 0) book(any, kLoss, std::norm(i2) / u.y / 1e3);  // |i|^2 z
  }
  for (const auto& t : m.transformers) {
    if (!t.enabled) continue;
    for (const auto& u : s.xfs)
      if (&m.transformers[static_cast<size_t>(u.xf)] == &t && (u.g1 > 0 || u.g2 > 0)) {
        for (int p : t.windings[0].nodes) {
          int any1 = s.node_of[static_cast<size_t>(m.busIndex(t.windings[0].bus))][static_cast<size_t>(p)];
          Complex vv = V(any1);
          if (enodeIdx(any1) >= 0) book(any1, kShunt, u.g1 * std::norm(vv) / 1e3);
        }
        for (int p : t.windings[1].nodes) {
          int any2 = s.node_of[static_cast<size_t>(m.busIndex(t.windings[1].bus))][static_cast<size_t>(p)];
          Complex vv = V(any2);
          if (enodeIdx(any2) >= 0) book(any2, kShunt, u.g2 * std::norm(vv) / 1e3);
        }
        break;  // the float shunt is stamped once per transformer
      }
  }
  return r;
}

}  // namespace gei::powerflow
