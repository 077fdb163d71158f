#include "utility_controller/lindist/LinDistModel.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace gei::lindist {

using feeder::Complex;
using feeder::Connection;

namespace {
// Balanced phasor of phase p (1-based), unit magnitude.
Complex phasor(int p) { return std::polar(1.0, -2.0 * std::numbers::pi / 3.0 * (p - 1)); }
}  // namespace

// alpha^(q-p) = phasor(q) / phasor(p).
Complex couple(Complex z_pq, int p, int q) { return z_pq * phasor(q) / phasor(p); }

int LinDistModel::busIndex(const std::string& name) const {
  std::string n = feeder::toLower(name);
  for (size_t i = 0; i < bus_names.size(); ++i)
    if (bus_names[i] == n) return static_cast<int>(i);
  return -1;
}

int LinDistModel::branchIndex(const std::string& name) const {
  std::string n = feeder::toLower(name);
  for (size_t i = 0; i < branches.size(); ++i)
    if (branches[i].name == n) return static_cast<int>(i);
  return -1;
}

LinDistModel buildLinDistModel(const feeder::FeederModel& f, double s_base_kva) {
  LinDistModel m;
  m.s_base_kva = s_base_kva;
  for (const auto& b : f.buses) {
    m.bus_names.push_back(b.name);
    m.bus_phases.push_back(b.phases);
    m.bus_kv_ll.push_back(b.kv_base_ll);
  }
  auto vbase = [&](int bus) { return m.bus_kv_ll[static_cast<size_t>(bus)] * 1e3 / std::sqrt(3.0); };
  for (const auto& l : f.lines) {
    Branch b;
    b.name = l.name;
    b.from_bus = f.busIndex(l.bus1);
    b.to_bus = f.busIndex(l.bus2);
    b.kind = BranchKind::Line;
    b.is_switch = l.is_switch;
    b.enabled = l.enabled;
    b.norm_amps = l.norm_amps;
    b.phases = l.phases1;
    std::sort(b.phases.begin(), b.phases.end());
    double zb = vbase(b.from_bus) * vbase(b.from_bus) / (s_base_kva * 1e3);
    for (int i = 0; i < l.nphases(); ++i)
      for (int j = 0; j < l.nphases(); ++j) {
        int p = l.phases1[static_cast<size_t>(i)], q = l.phases1[static_cast<size_t>(j)];
        Complex c = couple(l.z_ohm(i, j), p, q);
        b.rbar_ohm[static_cast<size_t>(p - 1)][static_cast<size_t>(q - 1)] = c.real();
        b.xbar_ohm[static_cast<size_t>(p - 1)][static_cast<size_t>(q - 1)] = c.imag();
        b.rbar_pu[static_cast<size_t>(p - 1)][static_cast<size_t>(q - 1)] = c.real() / zb;
        b.xbar_pu[static_cast<size_t>(p - 1)][static_cast<size_t>(q - 1)] = c.imag() / zb;
      }
    if (b.norm_amps > 0) b.rating_kva_per_phase = b.norm_amps * vbase(b.from_bus) / 1e3;
    m.branches.push_back(b);
  }
  // Transformers and regulator banks: one ideal-ratio branch per bus pair.
  std::map<std::pair<int, int>, size_t> by_pair;
  for (const auto& t : f.transformers) {
    if (!t.enabled) continue;
    int a = f.busIndex(t.windings[0].bus), c = f.busIndex(t.windings[1].bus);
    auto it = by_pair.find({a, c});
    if (it == by_pair.end()) {
      Branch b;
      b.name = t.bank.empty() ? t.name : t.bank;
      b.from_bus = a;
      b.to_bus = c;
      b.kind = BranchKind::Transformer;
      it = by_pair.emplace(std::make_pair(a, c), m.branches.size()).first;
      m.branches.push_back(b);
    }
    Branch& b = m.branches[it->second];
    const auto& w1 = t.windings[0];
    const auto& w2 = t.windings[1];
    // pu ratio: the rated kV ratio is absorbed by the bus bases; taps remain.
    double rated = w2.kv / w1.kv, bases = m.bus_kv_ll[static_cast<size_t>(c)] / m.bus_kv_ll[static_cast<size_t>(a)];
    double ratio = rated * w2.tap_pu / w1.tap_pu / bases;
    std::vector<int> phases = t.phases == 3 ? std::vector<int>{1, 2, 3} : std::vector<int>{w2.nodes[0]};
    if (t.phases == 1 && w2.conn == Connection::Delta) phases = w2.nodes;
    for (int p : phases) {
      b.ratio[static_cast<size_t>(p - 1)] = ratio;
      if (std::find(b.phases.begin(), b.phases.end(), p) == b.phases.end()) b.phases.push_back(p);
    }
    std::sort(b.phases.begin(), b.phases.end());
  }
  for (size_t i = 0; i < m.branches.size(); ++i) {
    m.incidence.push_back({m.branches[i].from_bus, static_cast<int>(i), +1});
    m.incidence.push_back({m.branches[i].to_bus, static_cast<int>(i), -1});
  }
  for (const auto& l : f.loads) {
    if (!l.enabled) continue;
    int bus = f.busIndex(l.bus);
    Complex s(l.kw, l.kvar);
    if (l.conn == Connection::Wye) {
      for (int p : l.nodes) m.nominal_loads.push_back({bus, p, l.kw / l.nphases, l.kvar / l.nphases});
      continue;
    }
    // Delta: S across (p, q) seen at node p is S V_p / (V_p - V_q) with balanced phasors.
    std::vector<std::pair<int, int>> units;
    if (l.nphases == 1) units = {{l.nodes[0], l.nodes[1]}};
    else units = {{l.nodes[0], l.nodes[1]}, {l.nodes[1], l.nodes[2]}, {l.nodes[2], l.nodes[0]}};
    Complex su = s / static_cast<double>(units.size());
    for (auto [p, q] : units) {
      Complex d = phasor(p) - phasor(q);
      Complex sp = su * phasor(p) / d, sq = -su * phasor(q) / d;
      m.nominal_loads.push_back({bus, p, sp.real(), sp.imag()});
      m.nominal_loads.push_back({bus, q, sq.real(), sq.imag()});
    }
  }
  for (const auto& c : f.capacitors) {
    if (!c.enabled) continue;
    int bus = f.busIndex(c.bus);
    // Rated kvar at rated kV; on the bus base (4.16/2.4018 vs 2.402 kV) it differs by < 0.1 %.
    double vrated = c.nphases == 1 ? c.kv : c.kv / std::sqrt(3.0);
    double vb = m.bus_kv_ll[static_cast<size_t>(bus)] / std::sqrt(3.0);
    for (int p : c.nodes) m.capacitors.push_back({bus, p, 0.0, -c.kvar / c.nphases * (vb * vb) / (vrated * vrated)});
  }
  return m;
}

}  // namespace gei::lindist
