#include "utility_controller/milp/BlackStartInput.h"

#include <cmath>
#include <string>

namespace gei::milp {

namespace {

bool subset(const PhaseSet& a, const PhaseSet& b) {
  for (int p = 0; p < 3; ++p)
    if (a[p] && !b[p]) return false;
  return true;
}
bool any(const PhaseSet& a) { return a[0] || a[1] || a[2]; }

}  // namespace

int tgBlock(const BlackStartInput& in) {
  if (in.tg.bus < 0 || in.tg.bus >= static_cast<int>(in.network.buses.size())) return -1;
  return in.network.buses[in.tg.bus].block;
}

std::vector<bool> sourceBlocks(const BlackStartInput& in) {
  std::vector<bool> src(in.network.blocks.size(), false);
  for (const auto& g : in.gfms)
    if (g.bus >= 0 && g.bus < static_cast<int>(in.network.buses.size())) {
      const int b = in.network.buses[g.bus].block;
      if (b >= 0 && b < static_cast<int>(src.size())) src[b] = true;
    }
  return src;
}

std::vector<std::string> validate(const BlackStartInput& in) {
  std::vector<std::string> e;
  const auto& net = in.network;
  const int n = in.horizon.n;
  const int nb = static_cast<int>(net.buses.size());
  const int nblk = static_cast<int>(net.blocks.size());
  const int nsw = static_cast<int>(net.switches.size());
  auto where = [](const std::string& list, std::size_t i, const std::string& field) {
    return list + "[" + std::to_string(i) + "]." + field;
  };
  if (n < 1) e.push_back("horizon.n: expected >= 1");
  if (in.horizon.dt_s <= 0) e.push_back("horizon.dt_s: expected > 0");
  if (!(net.base_kv_ll > 0) || !(net.base_kva > 0))
    e.push_back("network.base_kv_ll/base_kva: expected > 0");
  for (std::size_t i = 0; i < net.buses.size(); ++i) {
    const auto& b = net.buses[i];
    if (b.block < 0 || b.block >= nblk) e.push_back(where("buses", i, "block") + ": no such block");
    if (!any(b.phases)) e.push_back(where("buses", i, "phases") + ": no phase");
  }
  std::vector<int> switch_lines(net.switches.size(), 0);
  for (std::size_t i = 0; i < net.lines.size(); ++i) {
    const auto& l = net.lines[i];
    if (l.from < 0 || l.from >= nb || l.to < 0 || l.to >= nb || l.from == l.to) {
      e.push_back(where("lines", i, "from/to") + ": expected two distinct bus indices");
      continue;
    }
    if (!any(l.phases) || !subset(l.phases, net.buses[l.from].phases) ||
        !subset(l.phases, net.buses[l.to].phases))
      e.push_back(where("lines", i, "phases") + ": expected a non-empty subset of both buses' phases");
    if (!(l.rating_kva > 0)) e.push_back(where("lines", i, "rating_kva") + ": expected > 0");
    for (double r : l.v_ratio)
      if (!(r > 0) || !std::isfinite(r)) e.push_back(where("lines", i, "v_ratio") + ": expected > 0");
    if (!(l.z_base_ohm >= 0)) e.push_back(where("lines", i, "z_base_ohm") + ": expected >= 0");
    for (const auto& row : l.rbar_ohm)
      for (double v : row)
        if (!std::isfinite(v)) e.push_back(where("lines", i, "rbar_ohm") + ": not finite");
    for (const auto& row : l.xbar_ohm)
      for (double v : row)
        if (!std::isfinite(v)) e.push_back(where("lines", i, "xbar_ohm") + ": not finite");
    const int ba = net.buses[l.from].block, bb = net.buses[l.to].block;
    if (l.switch_index < 0) {
      if (ba != bb) e.push_back(where("lines", i, "switch_index") +
                                ": a line between two blocks must be a switch");
    } else if (l.switch_index >= nsw) {
      e.push_back(where("lines", i, "switch_index") + ": no such switch");
    } else {
      ++switch_lines[static_cast<std::size_t>(l.switch_index)];
      const auto& s = net.switches[static_cast<std::size_t>(l.switch_index)];
      if (!((ba == s.block_a && bb == s.block_b) || (ba == s.block_b && bb == s.block_a)))
        e.push_back(where("lines", i, "from/to") + ": ends are not in the blocks of switch " + s.name);
    }
  }
  // The lines inside the blocks must form trees (LinDist3Flow is radial and the
  // model relies on it, see linePower12 in BlackStartModel.cpp).
  {
    std::vector<int> parent(net.buses.size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
    auto find = [&parent](int b) {
      while (parent[b] != b) b = parent[b] = parent[parent[b]];
      return b;
    };
    for (std::size_t i = 0; i < net.lines.size(); ++i) {
      const auto& l = net.lines[i];
      if (l.switch_index >= 0 || l.from < 0 || l.from >= nb || l.to < 0 || l.to >= nb) continue;
      const int a = find(l.from), b = find(l.to);
      if (a == b) e.push_back(where("lines", i, "from/to") + ": closes a loop inside a block (expected a radial block)");
      parent[a] = b;
    }
  }
  for (std::size_t i = 0; i < net.switches.size(); ++i) {
    const auto& s = net.switches[i];
    if (s.block_a < 0 || s.block_a >= nblk || s.block_b < 0 || s.block_b >= nblk ||
        s.block_a == s.block_b) {
      e.push_back(where("switches", i, "blocks") + ": expected two distinct block indices");
      continue;
    }
    if (switch_lines[i] != 1)
      e.push_back(where("switches", i, "name") + ": expected exactly one line modelling " + s.name);
    const auto& a = net.blocks[static_cast<std::size_t>(s.block_a)];
    const auto& b = net.blocks[static_cast<std::size_t>(s.block_b)];
    if (s.closed_now && (!a.energized_now || !b.energized_now || a.island_now != b.island_now))
      e.push_back(where("switches", i, "closed_now") +
                  ": a closed switch must join two energized blocks of one island");
  }
  for (std::size_t i = 0; i < net.blocks.size(); ++i)
    if (net.blocks[i].energized_now && net.blocks[i].island_now < 0)
      e.push_back(where("blocks", i, "island_now") + ": an energized block needs an island id");
  for (std::size_t i = 0; i < in.gfms.size(); ++i) {
    const auto& g = in.gfms[i];
    if (g.bus < 0 || g.bus >= nb || !net.buses[g.bus].is_gfm_bus)
      e.push_back(where("gfms", i, "bus") + ": expected a bus marked is_gfm_bus");
    if (!(g.s_rated_kva > 0) || !(g.h_s > 0) || !(g.damping_pu + g.droop_pu > 0) || !(g.f_nom_hz > 0))
      e.push_back(where("gfms", i, "s_rated_kva/h_s/damping+droop/f_nom") + ": expected > 0");
    if (!(g.e_max_kwh >= 0) || g.e_now_kwh < -1e-9 || g.e_now_kwh > g.e_max_kwh + 1e-9)
      e.push_back(where("gfms", i, "e_now_kwh") + ": expected 0 <= e_now <= e_max");
    if (!(g.governor_tau_s > 0)) e.push_back(where("gfms", i, "governor_tau_s") + ": expected > 0");
    if (!(g.e_min_kwh >= 0) || g.e_min_kwh > g.e_max_kwh + 1e-9)
      e.push_back(where("gfms", i, "e_min_kwh") + ": expected 0 <= e_min <= e_max");
    if (!(g.step_mismatch_kw >= 0) || !std::isfinite(g.step_mismatch_kw))
      e.push_back(where("gfms", i, "step_mismatch_kw") + ": expected a finite number >= 0");
    if (!(g.first_step_scale > 0) || g.first_step_scale > 1.0)
      e.push_back(where("gfms", i, "first_step_scale") + ": expected in (0, 1]");
    if (!(g.f_min_hz < g.f_max_hz)) e.push_back(where("gfms", i, "f_min_hz/f_max_hz") + ": expected f_min_hz < f_max_hz");
    if (!(g.rocof_max_hz_per_s > 0) || !(g.nadir_max_dev_hz > 0) || !(g.qss_max_dev_hz > 0))
      e.push_back(where("gfms", i, "limits") + ": expected > 0");
    if (g.syn_min_hz > g.syn_max_hz) e.push_back(where("gfms", i, "syn_min_hz") + ": above syn_max_hz");
  }
  auto checkSeries = [&](const std::vector<double>& v, const std::string& field) {
    if (static_cast<int>(v.size()) != n) {
      e.push_back(field + ": expected " + std::to_string(n) + " values, got " + std::to_string(v.size()));
      return;
    }
    for (double x : v)
      if (!std::isfinite(x)) e.push_back(field + ": not finite");
  };
  for (std::size_t i = 0; i < in.pvs.size(); ++i) {
    const auto& p = in.pvs[i];
    if (p.bus < 0 || p.bus >= nb || !any(p.phases) || !subset(p.phases, net.buses[p.bus].phases))
      e.push_back(where("pvs", i, "bus/phases") + ": expected a bus with these phases");
    checkSeries(p.forecast_kw, where("pvs", i, "forecast_kw"));
  }
  for (std::size_t i = 0; i < in.houses.size(); ++i) {
    const auto& h = in.houses[i];
    if (h.bus < 0 || h.bus >= nb || !any(h.phases) || !subset(h.phases, net.buses[h.bus].phases))
      e.push_back(where("houses", i, "bus/phases") + ": expected a bus with these phases");
    if (h.has_gei) {
      checkSeries(h.lower_kw, where("houses", i, "lower_kw"));
      checkSeries(h.upper_kw, where("houses", i, "upper_kw"));
      if (h.lower_kw.size() == h.upper_kw.size())
        for (std::size_t k = 0; k < h.lower_kw.size(); ++k)
          if (h.lower_kw[k] > h.upper_kw[k] + 1e-9)
            e.push_back(where("houses", i, "lower_kw") + "[" + std::to_string(k) + "]: above upper_kw");
    } else {
      checkSeries(h.forecast_kw, where("houses", i, "forecast_kw"));
    }
    if (h.picked_up_now && h.bus >= 0 && h.bus < nb &&
        !net.blocks[static_cast<std::size_t>(net.buses[h.bus].block)].energized_now)
      e.push_back(where("houses", i, "picked_up_now") + ": the house's block is not energized");
  }
  if (in.tg.bus >= 0) {
    if (in.tg.bus >= nb || !net.buses[in.tg.bus].is_tg_bus)
      e.push_back("tg.bus: expected a bus marked is_tg_bus");
    if (static_cast<int>(in.tg.available.size()) != n)
      e.push_back("tg.available: expected " + std::to_string(n) + " values");
    if (!(in.tg.s_rated_kva > 0)) e.push_back("tg.s_rated_kva: expected > 0");
    const int tb = tgBlock(in);
    const auto src = sourceBlocks(in);
    if (tb >= 0 && tb < nblk && src[static_cast<std::size_t>(tb)])
      e.push_back("tg.bus: the TG block must not hold a GFM");
  }
  const auto& o = in.options;
  if (!(o.time_limit_s > 0) || !(o.rel_gap >= 0) || o.threads < 1 || !(o.eps_flow_kw > 0) ||
      !(o.eps_f_hz > 0) || !(o.shed_penalty > 1) || o.polygon_sides < 12)
    e.push_back("options: expected time_limit_s > 0, rel_gap >= 0, threads >= 1, eps > 0, "
                "shed_penalty > 1, polygon_sides >= 12");
  if (!(o.capacity_fraction > 0 && o.capacity_fraction <= 1))
    e.push_back("options.capacity_fraction: expected in (0, 1]");
  if (!(o.accept_gap >= 0)) e.push_back("options.accept_gap: expected >= 0");
  if (!(o.min_full_milp_s >= 0)) e.push_back("options.min_full_milp_s: expected >= 0 (seconds)");
  if (!(o.bound_time_s >= 0)) e.push_back("options.bound_time_s: expected >= 0 (seconds)");
  if (!(o.block_weight_kwh >= 0)) e.push_back("options.block_weight_kwh: expected >= 0");
  return e;
}

}  // namespace gei::milp
