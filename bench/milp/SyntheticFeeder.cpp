#include "bench/milp/SyntheticFeeder.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "utility_controller/milp/BlackStartPlan.h"

namespace gei::milp::bench {

namespace {

struct Gen {
  BlackStartInput in;
  std::mt19937 rng;
  explicit Gen(std::uint32_t seed) : rng(seed) {}
  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  int block(const std::string& name) {
    in.network.blocks.push_back(Block{name, false, -1});
    return static_cast<int>(in.network.blocks.size()) - 1;
  }
  int bus(const std::string& name, int blk, PhaseSet ph, bool gfm = false, bool tg = false) {
    in.network.buses.push_back(Bus{name, ph, blk, gfm, tg});
    return static_cast<int>(in.network.buses.size()) - 1;
  }
  void line(int from, int to, int sw = -1) {
    Line l;
    l.name = in.network.buses[from].name + "-" + in.network.buses[to].name;
    l.from = from;
    l.to = to;
    int nph = 0;
    for (int p = 0; p < 3; ++p) {
      l.phases[p] = in.network.buses[from].phases[p] && in.network.buses[to].phases[p];
      nph += l.phases[p] ? 1 : 0;
    }
    const double r = sw >= 0 ? 0.0005 : uni(0.02, 0.12), x = sw >= 0 ? 0.0005 : uni(0.03, 0.15);
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) {
        if (!l.phases[p] || !l.phases[q]) continue;
        l.rbar_ohm[p][q] = p == q ? r : 0.3 * r;
        l.xbar_ohm[p][q] = p == q ? x : 0.35 * x;
      }
    l.rating_kva = nph == 3 ? 400.0 : 150.0;
    l.switch_index = sw;
    in.network.lines.push_back(l);
  }
};

}  // namespace

BlackStartInput syntheticFeeder(double gei_fraction, std::uint32_t seed, SimSeconds t0_s, SimSeconds tg_back_s) {
  Gen g(seed);
  auto& in = g.in;
  const int n = 12;
  in.horizon = Horizon{n, 900, t0_s};
  in.network.base_kv_ll = 4.16;
  in.network.base_kva = 1000.0;
  const PhaseSet abc{true, true, true};
  // Blocks with the paper's names and sizes (buses per block ~ the real feeder).
  const int sizes[11] = {20, 7, 11, 20, 5, 13, 16, 9, 15, 4, 10};
  std::vector<std::vector<int>> buses(11);
  for (int b = 0; b < 11; ++b) {
    const int blk = g.block("B" + std::to_string(b + 1));
    for (int i = 0; i < sizes[b]; ++i) {
      // The first third of a block is the three-phase trunk, the rest laterals.
      PhaseSet ph = abc;
      if (i > sizes[b] / 3) {
        ph = PhaseSet{false, false, false};
        ph[static_cast<std::size_t>((i + b) % 3)] = true;
      }
      buses[b].push_back(g.bus("b" + std::to_string(b + 1) + "_" + std::to_string(i), blk, ph));
    }
    // A tree: trunk chain, each lateral bus hangs off the trunk or the previous lateral of its phase.
    for (int i = 1; i < sizes[b]; ++i) {
      int parent = i - 1;
      if (i > sizes[b] / 3) {
        parent = static_cast<int>(g.rng() % static_cast<unsigned>(sizes[b] / 3 + 1));
        for (int j = i - 1; j > sizes[b] / 3; --j)
          if (in.network.buses[buses[b][j]].phases == in.network.buses[buses[b][i]].phases) {
            parent = j;
            break;
          }
      }
      g.line(buses[b][parent], buses[b][i]);
    }
  }
  const int g1 = g.block("G1"), g2 = g.block("G2"), tgb = g.block("TG");
  const int bus_g1 = g.bus("51r", g1, abc, true), bus_g2 = g.bus("89r", g2, abc, true);
  const int bus_tg = g.bus("150", tgb, abc, false, true);
  auto trunk = [&](int b) { return buses[b][static_cast<std::size_t>(g.rng() % static_cast<unsigned>(sizes[b] / 3 + 1))]; };
  struct Sw { const char* name; SwitchKind kind; int a_bus, b_bus; };
  const Sw sws[14] = {
      {"S1", SwitchKind::Esw, trunk(0), buses[1][0]},   {"S2", SwitchKind::Esw, trunk(1), buses[3][0]},
      {"S3", SwitchKind::Esw, trunk(1), buses[2][0]},   {"S4", SwitchKind::Esw, trunk(3), buses[6][0]},
      {"S5", SwitchKind::Esw, bus_g1, trunk(3)},        {"S6", SwitchKind::Esw, trunk(5), buses[4][0]},
      {"S7", SwitchKind::Ssw, trunk(0), buses[5][0]},   {"S8", SwitchKind::Esw, trunk(5), buses[8][0]},
      {"S9", SwitchKind::Esw, trunk(8), trunk(6)},      {"S10", SwitchKind::Esw, trunk(8), buses[9][0]},
      {"S11", SwitchKind::Esw, trunk(8), buses[7][0]},  {"S12", SwitchKind::Esw, trunk(8), buses[10][0]},
      {"S13", SwitchKind::Esw, bus_g2, trunk(10)},      {"S14", SwitchKind::Ssw, buses[0][0], bus_tg}};
  for (int s = 0; s < 14; ++s) {
    Switch sw;
    sw.name = sws[s].name;
    sw.kind = sws[s].kind;
    sw.block_a = in.network.buses[sws[s].a_bus].block;
    sw.block_b = in.network.buses[sws[s].b_bus].block;
    in.network.switches.push_back(sw);
    g.line(sws[s].a_bus, sws[s].b_bus, s);
  }
  for (const auto& [name, b] : {std::pair{"BESS1", bus_g1}, std::pair{"BESS2", bus_g2}}) {
    Gfm m;
    m.name = name;
    m.bus = b;
    m.s_rated_kva = 24.5;
    m.e_max_kwh = 100.0;
    m.e_now_kwh = 80.0;
    m.h_s = 5.0;
    m.damping_pu = 5.0;
    m.droop_pu = 20.0;
    m.gamma = 0.5;
    m.rocof_max_hz_per_s = 1.0;
    m.nadir_max_dev_hz = 1.0;
    m.qss_max_dev_hz = 1.0;
    m.syn_min_hz = -0.5;
    m.syn_max_hz = 0.5;
    in.gfms.push_back(m);
  }
  // PVs with the paper's sizes; forecast rising through the late morning.
  const double pv_kw[8] = {24.5, 44.1, 24.5, 24.5, 24.5, 12.25, 24.5, 24.5};
  const int pv_block[8] = {0, 1, 2, 3, 5, 7, 10, 6};
  for (int i = 0; i < 8; ++i) {
    Pv p;
    p.name = "PV" + std::to_string(i + 1);
    p.bus = buses[pv_block[i]][1];
    p.phases = in.network.buses[p.bus].phases;
    for (int k = 0; k < n; ++k) {
      const double hour = static_cast<double>(t0_s + k * 900) / 3600.0 + 0.125;
      p.forecast_kw.push_back(pv_kw[i] * std::clamp(0.25 + 0.75 * std::sin((hour - 6.0) / 12.0 * M_PI), 0.0, 1.0));
    }
    in.pvs.push_back(p);
  }
  // 85 houses on non-trunk-head buses, GEI for the first gei_fraction of a shuffled order.
  std::vector<int> load_buses;
  for (int b = 0; b < 11; ++b)
    for (int i = 1; i < sizes[b]; ++i) load_buses.push_back(buses[b][i]);
  std::shuffle(load_buses.begin(), load_buses.end(), g.rng);
  std::vector<int> order(85);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), g.rng);
  const int n_gei = static_cast<int>(std::lround(gei_fraction * 85));
  for (int h = 0; h < 85; ++h) {
    House hs;
    hs.id = "H" + std::to_string(h + 1);
    hs.bus = load_buses[static_cast<std::size_t>(h) % load_buses.size()];
    const auto& bph = in.network.buses[hs.bus].phases;
    for (int p = 0; p < 3 && !hs.phases[0] && !hs.phases[1] && !hs.phases[2]; ++p)
      if (bph[(p + h) % 3]) hs.phases[(p + h) % 3] = true;
    hs.kvar_per_kw = 0.3;
    hs.has_gei = std::find(order.begin(), order.begin() + n_gei, h) != order.begin() + n_gei;
    const double base = g.uni(1.5, 3.5);
    for (int k = 0; k < n; ++k) {
      const double load = base * (1.0 + 0.1 * std::sin(0.5 * k + h));
      if (hs.has_gei) {
        // Battery and rooftop PV give room below the base load; HVAC above it.
        hs.lower_kw.push_back(std::max(-2.0, load - g.uni(2.0, 4.0)));
        hs.upper_kw.push_back(load + g.uni(2.0, 4.0));
      } else {
        hs.forecast_kw.push_back(load);
      }
    }
    in.houses.push_back(hs);
  }
  in.tg.bus = bus_tg;
  in.tg.s_rated_kva = 5000.0;
  for (int k = 0; k < n; ++k) in.tg.available.push_back(t0_s + k * 900 >= tg_back_s);
  return in;
}

BlackStartInput advance(const BlackStartInput& in, const BlackStartPlan& plan, SimSeconds tg_back_s) {
  BlackStartInput next = in;
  const int n = in.horizon.n;
  next.horizon.t0_s += in.horizon.dt_s;
  auto& net = next.network;
  for (std::size_t s = 0; s < net.switches.size(); ++s) net.switches[s].closed_now = plan.switch_closed[s][0];
  // Islands from the closed switches (union-find over blocks).
  std::vector<int> parent(net.blocks.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](int b) {
    while (parent[b] != b) b = parent[b] = parent[parent[b]];
    return b;
  };
  for (const auto& s : net.switches)
    if (s.closed_now) parent[find(s.block_a)] = find(s.block_b);
  for (std::size_t b = 0; b < net.blocks.size(); ++b) {
    net.blocks[b].energized_now = plan.block_energized[b][0];
    net.blocks[b].island_now = net.blocks[b].energized_now ? find(static_cast<int>(b)) : -1;
  }
  for (std::size_t g = 0; g < next.gfms.size(); ++g) {
    double p = 0.0;
    for (int q = 0; q < 3; ++q)
      if (!plan.gfms[g].p_kw[q].empty()) p += plan.gfms[g].p_kw[q][0];
    next.gfms[g].p_now_kw = p;
    next.gfms[g].e_now_kwh = std::clamp(plan.gfms[g].e_kwh[0], 0.0, next.gfms[g].e_max_kwh);
    next.gfms[g].f_now_hz = plan.gfms[g].f_hz[0];
  }
  auto shift = [n](std::vector<double>& v) {
    std::rotate(v.begin(), v.begin() + 1, v.end());
    v[static_cast<std::size_t>(n - 1)] = v[static_cast<std::size_t>(n - 2)];
  };
  for (auto& p : next.pvs) shift(p.forecast_kw);
  for (std::size_t h = 0; h < next.houses.size(); ++h) {
    auto& hs = next.houses[h];
    if (hs.has_gei) {
      shift(hs.lower_kw);
      shift(hs.upper_kw);
    } else {
      shift(hs.forecast_kw);
      hs.picked_up_now = plan.houses[h].picked_up[0];
    }
  }
  for (int k = 0; k < n; ++k) next.tg.available[k] = next.horizon.t0_s + k * 900 >= tg_back_s;
  return next;
}

}  // namespace gei::milp::bench
