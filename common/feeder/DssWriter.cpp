#include "common/feeder/DssWriter.h"

#include <cstdio>
#include <sstream>

namespace gei::feeder {
namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

std::string busRef(const std::string& bus, const std::vector<int>& nodes) {
  std::string s = bus;
  for (int n : nodes) s += "." + std::to_string(n);
  return s;
}

std::string lowerTriangle(const PhaseMatrix& m, bool imag) {
  std::string s = "[";
  for (int i = 0; i < m.n; ++i) {
    if (i) s += " |";
    for (int j = 0; j <= i; ++j) s += " " + num(imag ? m(i, j).imag() : m(i, j).real());
  }
  return s + " ]";
}

const char* conn(Connection c) { return c == Connection::Wye ? "wye" : "delta"; }

}  // namespace

void writeDss(const FeederModel& m, std::ostream& out, const std::string& header, const std::string& coords_file) {
  std::stringstream hs(header);
  std::string h;
  while (std::getline(hs, h)) out << "! " << h << "\n";
  out << "\nClear\nSet DefaultBaseFrequency=" << num(m.base_freq_hz) << "\n\n";
  const Source& s = m.source;
  out << "New object=circuit." << (m.name.empty() ? "feeder" : m.name) << "\n~ basekv=" << num(s.kv_base_ll)
      << " bus1=" << s.bus << " pu=" << num(s.pu) << " angle=" << num(s.angle_deg) << " r1=" << num(s.r1)
      << " x1=" << num(s.x1) << " r0=" << num(s.r0) << " x0=" << num(s.x0) << "\n\n";
  for (const auto& c : m.linecodes) {
    out << "New LineCode." << c.name << " nphases=" << c.nphases << " units=" << unitName(c.units);
    if (c.norm_amps > 0) out << " normamps=" << num(c.norm_amps);
    out << "\n~ rmatrix=" << lowerTriangle(c.r_ohm_per_unit, false) << "\n~ xmatrix="
        << lowerTriangle(c.x_ohm_per_unit, false) << "\n~ cmatrix=" << lowerTriangle(c.c_nf_per_unit, false)
        << "\n";
  }
  out << "\n";
  for (const auto& l : m.lines) {
    out << "New Line." << l.name << " phases=" << l.nphases() << " bus1=" << busRef(l.bus1, l.phases1)
        << " bus2=" << busRef(l.bus2, l.phases2);
    if (l.is_switch) out << " switch=yes";  // first: switch=yes resets the impedance in OpenDSS
    if (!l.linecode.empty()) {
      out << " linecode=" << l.linecode;
    } else {
      out << "\n~ rmatrix=" << lowerTriangle(l.r_per_unit, false) << " xmatrix=" << lowerTriangle(l.x_per_unit, false)
          << " cmatrix=" << lowerTriangle(l.c_nf_per_unit, false) << "\n~";
    }
    out << " length=" << num(l.length) << " units=" << unitName(l.units);
    if (l.linecode.empty() && l.norm_amps > 0) out << " normamps=" << num(l.norm_amps);
    if (!l.enabled) out << " enabled=no";
    out << "\n";
  }
  out << "\n";
  for (const auto& t : m.transformers) {
    out << "New Transformer." << t.name << " phases=" << t.phases << " windings=2 xhl=" << num(t.xhl_percent)
        << " ppm=" << num(t.ppm);
    if (!t.bank.empty()) out << " bank=" << t.bank;
    if (!t.enabled) out << " enabled=no";
    out << "\n";
    for (size_t k = 0; k < t.windings.size(); ++k) {
      const auto& w = t.windings[k];
      out << "~ wdg=" << k + 1 << " bus=" << busRef(w.bus, w.nodes) << " conn=" << conn(w.conn) << " kv=" << num(w.kv)
          << " kva=" << num(w.kva) << " %r=" << num(w.r_percent) << " tap=" << num(w.tap_pu) << "\n";
    }
  }
  for (const auto& r : m.regcontrols) {
    out << "New RegControl." << r.name << " transformer=" << r.transformer << " winding=" << r.winding
        << " vreg=" << num(r.vreg) << " band=" << num(r.band) << " ptratio=" << num(r.ptratio)
        << " ctprim=" << num(r.ctprim) << " r=" << num(r.r) << " x=" << num(r.x) << " delay=" << num(r.delay_s)
        << " maxtapchange=" << r.max_tap_change << "\n";
  }
  out << "\n";
  for (const auto& c : m.capacitors) {
    out << "New Capacitor." << c.name << " bus1=" << busRef(c.bus, c.nodes) << " phases=" << c.nphases
        << " conn=" << conn(c.conn) << " kvar=" << num(c.kvar) << " kv=" << num(c.kv);
    if (!c.enabled) out << " enabled=no";
    out << "\n";
  }
  out << "\n";
  for (const auto& l : m.loads) {
    out << "New Load." << l.name << " bus1=" << busRef(l.bus, l.nodes) << " phases=" << l.nphases
        << " conn=" << conn(l.conn) << " model=" << l.model << " kv=" << num(l.kv) << " kw=" << num(l.kw)
        << " kvar=" << num(l.kvar);
    if (!l.enabled) out << " enabled=no";
    out << "\n";
  }
  out << "\nSet VoltageBases=[";
  for (size_t i = 0; i < m.voltage_bases_kv.size(); ++i) out << (i ? " " : "") << num(m.voltage_bases_kv[i]);
  out << "]\nCalcVoltageBases\n";
  if (!coords_file.empty()) out << "Buscoords " << coords_file << "\n";
}

void writeBusCoords(const FeederModel& m, std::ostream& out) {
  for (const auto& b : m.buses)
    if (b.has_coords) out << b.name << " " << num(b.x) << " " << num(b.y) << "\n";
}

}  // namespace gei::feeder
