#include "utility_controller/lindist/LinDistSolve.h"

#include <cmath>

#include "common/core/Error.h"

namespace gei::lindist {

LinDistSolution solveLinDist(const LinDistModel& m, const std::vector<bool>& closed,
                             const std::vector<LinDistSource>& sources, const std::vector<NodalPower>& powers) {
  const size_t nb = m.bus_names.size(), nl = m.branches.size();
  if (closed.size() != nl) throw InputError("LinDist solve: " + std::to_string(closed.size()) + " branch flags for " +
                                            std::to_string(nl) + " branches");
  std::vector<std::vector<int>> adj(nb);
  for (size_t b = 0; b < nl; ++b)
    if (closed[b]) {
      adj[static_cast<size_t>(m.branches[b].from_bus)].push_back(static_cast<int>(b));
      adj[static_cast<size_t>(m.branches[b].to_bus)].push_back(static_cast<int>(b));
    }
  LinDistSolution s;
  s.v_pu.assign(nb, {0.0, 0.0, 0.0});
  s.energized.assign(nb, false);
  s.island_of_bus.assign(nb, -1);
  s.p_kw.assign(nl, {0.0, 0.0, 0.0});
  s.q_kvar.assign(nl, {0.0, 0.0, 0.0});
  std::vector<std::array<double, 3>> p_bus(nb, {0, 0, 0}), q_bus(nb, {0, 0, 0});
  for (const auto& x : powers) {
    if (x.bus < 0 || static_cast<size_t>(x.bus) >= nb || x.phase < 1 || x.phase > 3)
      throw InputError("LinDist solve: nodal power at an unknown bus or phase");
    p_bus[static_cast<size_t>(x.bus)][static_cast<size_t>(x.phase - 1)] += x.p_kw;
    q_bus[static_cast<size_t>(x.bus)][static_cast<size_t>(x.phase - 1)] += x.q_kvar;
  }
  std::vector<int> parent_branch(nb, -1);
  for (size_t k = 0; k < sources.size(); ++k) {
    int root = m.busIndex(sources[k].bus);
    if (root < 0) throw InputError("LinDist solve: source at unknown bus '" + sources[k].bus + "'");
    if (s.island_of_bus[static_cast<size_t>(root)] >= 0)
      throw InputError("LinDist solve: sources at " + sources[k].bus + " and " +
                       sources[static_cast<size_t>(s.island_of_bus[static_cast<size_t>(root)])].bus +
                       " share an island (the direct solve needs one source per island)");
    // Breadth-first tree from the source.
    std::vector<int> order{root};
    s.island_of_bus[static_cast<size_t>(root)] = static_cast<int>(k);
    for (size_t i = 0; i < order.size(); ++i) {
      int u = order[i];
      for (int b : adj[static_cast<size_t>(u)]) {
        if (b == parent_branch[static_cast<size_t>(u)]) continue;
        const Branch& br = m.branches[static_cast<size_t>(b)];
        int w = br.from_bus == u ? br.to_bus : br.from_bus;
        if (s.island_of_bus[static_cast<size_t>(w)] >= 0)
          throw InputError("LinDist solve: the island of source " + sources[k].bus + " is not radial (at bus " +
                           m.bus_names[static_cast<size_t>(w)] + ")");
        s.island_of_bus[static_cast<size_t>(w)] = static_cast<int>(k);
        parent_branch[static_cast<size_t>(w)] = b;
        order.push_back(w);
      }
    }
    // Powers up (lossless), then voltages down.
    std::vector<std::array<double, 3>> pd = p_bus, qd = q_bus;
    for (size_t i = order.size(); i-- > 1;) {
      int u = order[i];
      int b = parent_branch[static_cast<size_t>(u)];
      const Branch& br = m.branches[static_cast<size_t>(b)];
      int up = br.from_bus == u ? br.to_bus : br.from_bus;
      double dir = br.from_bus == up ? 1.0 : -1.0;  // flows are from -> to
      for (int p = 0; p < 3; ++p) {
        s.p_kw[static_cast<size_t>(b)][static_cast<size_t>(p)] = dir * pd[static_cast<size_t>(u)][static_cast<size_t>(p)];
        s.q_kvar[static_cast<size_t>(b)][static_cast<size_t>(p)] = dir * qd[static_cast<size_t>(u)][static_cast<size_t>(p)];
        pd[static_cast<size_t>(up)][static_cast<size_t>(p)] += pd[static_cast<size_t>(u)][static_cast<size_t>(p)];
        qd[static_cast<size_t>(up)][static_cast<size_t>(p)] += qd[static_cast<size_t>(u)][static_cast<size_t>(p)];
      }
    }
    std::vector<std::array<double, 3>> v2(nb, {0, 0, 0});
    for (int p : m.bus_phases[static_cast<size_t>(root)]) v2[static_cast<size_t>(root)][static_cast<size_t>(p - 1)] = sources[k].v_pu * sources[k].v_pu;
    for (size_t i = 1; i < order.size(); ++i) {
      int u = order[i];
      int b = parent_branch[static_cast<size_t>(u)];
      const Branch& br = m.branches[static_cast<size_t>(b)];
      int up = br.from_bus == u ? br.to_bus : br.from_bus;
      bool forward = br.from_bus == up;
      const auto& P = s.p_kw[static_cast<size_t>(b)];
      const auto& Q = s.q_kvar[static_cast<size_t>(b)];
      for (int p : br.phases) {
        size_t a = static_cast<size_t>(p - 1);
        double vu = v2[static_cast<size_t>(up)][a];
        double out;
        if (br.kind == BranchKind::Transformer) {
          double r2 = br.ratio[a] * br.ratio[a];
          out = forward ? vu * r2 : vu / r2;
        } else {
          double drop = 0.0;
          for (int q : br.phases) {
            size_t c = static_cast<size_t>(q - 1);
            drop += 2.0 * (br.rbar_pu[a][c] * P[c] + br.xbar_pu[a][c] * Q[c]) / m.s_base_kva;
          }
          out = forward ? vu - drop : vu + drop;
        }
        v2[static_cast<size_t>(u)][a] = out;
      }
    }
    for (int u : order) {
      s.energized[static_cast<size_t>(u)] = true;
      for (int p : m.bus_phases[static_cast<size_t>(u)])
        s.v_pu[static_cast<size_t>(u)][static_cast<size_t>(p - 1)] = std::sqrt(std::max(0.0, v2[static_cast<size_t>(u)][static_cast<size_t>(p - 1)]));
    }
  }
  return s;
}

}  // namespace gei::lindist
