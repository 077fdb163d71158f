#pragma once
// Small hand-checkable feeders for the black-start MILP tests.
#include <string>
#include <vector>

#include "utility_controller/milp/BlackStartInput.h"

namespace gei::milp::test {

inline PhaseSet abc() { return {true, true, true}; }

struct SmallFeeder {
  BlackStartInput in;

  explicit SmallFeeder(int n = 6) {
    in.horizon.n = n;
    in.horizon.dt_s = 900;
    in.network.base_kv_ll = 4.16;
    in.network.base_kva = 1000.0;
    in.options.time_limit_s = 20.0;
    in.options.rel_gap = 1e-4;
  }
  int n() const { return in.horizon.n; }
  int block(const std::string& name, bool energized = false, int island = -1) {
    in.network.blocks.push_back(Block{name, energized, energized ? island : -1});
    return static_cast<int>(in.network.blocks.size()) - 1;
  }
  int bus(const std::string& name, int blk, bool gfm = false, bool tg = false, PhaseSet ph = abc()) {
    in.network.buses.push_back(Bus{name, ph, blk, gfm, tg});
    return static_cast<int>(in.network.buses.size()) - 1;
  }
  int line(int from, int to, double r_ohm = 0.1, double x_ohm = 0.1, double rating = 300.0, int sw = -1) {
    Line l;
    l.name = in.network.buses[from].name + "-" + in.network.buses[to].name;
    l.from = from;
    l.to = to;
    for (int p = 0; p < 3; ++p) l.phases[p] = in.network.buses[from].phases[p] && in.network.buses[to].phases[p];
    for (int p = 0; p < 3; ++p) {
      l.rbar_ohm[p][p] = r_ohm;
      l.xbar_ohm[p][p] = x_ohm;
    }
    l.rating_kva = rating;
    l.switch_index = sw;
    in.network.lines.push_back(l);
    return static_cast<int>(in.network.lines.size()) - 1;
  }
  int sw(const std::string& name, SwitchKind kind, int from_bus, int to_bus, bool closed = false) {
    Switch s;
    s.name = name;
    s.kind = kind;
    s.block_a = in.network.buses[from_bus].block;
    s.block_b = in.network.buses[to_bus].block;
    s.closed_now = closed;
    in.network.switches.push_back(s);
    const int idx = static_cast<int>(in.network.switches.size()) - 1;
    line(from_bus, to_bus, 0.001, 0.001, 300.0, idx);
    return idx;
  }
  Gfm& gfm(const std::string& name, int b, double s_kva = 30.0, double e_kwh = 100.0) {
    Gfm g;
    g.name = name;
    g.bus = b;
    g.s_rated_kva = s_kva;
    g.e_max_kwh = e_kwh;
    g.e_now_kwh = e_kwh;
    g.h_s = 5.0;
    g.damping_pu = 0.0;
    g.droop_pu = 20.0;
    g.gamma = 0.5;
    g.rocof_max_hz_per_s = 10.0;
    g.nadir_max_dev_hz = 10.0;
    g.qss_max_dev_hz = 3.0;
    g.syn_min_hz = -1.0;
    g.syn_max_hz = 1.0;
    in.gfms.push_back(g);
    return in.gfms.back();
  }
  House& geiHouse(const std::string& id, int b, double lower, double upper, PhaseSet ph = abc()) {
    House h;
    h.id = id;
    h.bus = b;
    h.phases = ph;
    h.has_gei = true;
    h.lower_kw.assign(n(), lower);
    h.upper_kw.assign(n(), upper);
    h.kvar_per_kw = 0.2;
    in.houses.push_back(h);
    return in.houses.back();
  }
  House& passiveHouse(const std::string& id, int b, double kw, PhaseSet ph = abc()) {
    House h;
    h.id = id;
    h.bus = b;
    h.phases = ph;
    h.has_gei = false;
    h.forecast_kw.assign(n(), kw);
    h.kvar_per_kw = 0.2;
    in.houses.push_back(h);
    return in.houses.back();
  }
  Pv& pv(const std::string& name, int b, double kw) {
    Pv p;
    p.name = name;
    p.bus = b;
    p.phases = in.network.buses[b].phases;
    p.forecast_kw.assign(n(), kw);
    in.pvs.push_back(p);
    return in.pvs.back();
  }
  void tg(int b, double s_kva, int available_from_interval) {
    in.tg.bus = b;
    in.tg.s_rated_kva = s_kva;
    in.tg.available.assign(n(), false);
    for (int k = available_from_interval - 1; k < n(); ++k)
      if (k >= 0) in.tg.available[k] = true;
  }
};

}  // namespace gei::milp::test
