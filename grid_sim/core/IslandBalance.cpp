#include "grid_sim/core/IslandBalance.h"

#include <algorithm>
#include <cmath>

namespace gei::gridsim {

double pvAvailableKw(const scenario::PvSpec& pv, double ghi_w_m2) {
  return std::clamp(ghi_w_m2 / 1000.0, 0.0, 1.0) * pv.p_rated_kw;
}

IslandBalance::IslandBalance(const scenario::Scenario& s)
    : s_(s), gfms_(s.gfms.size()), pvs_(s.pvs.size()) {
  for (size_t g = 0; g < s.gfms.size(); ++g) gfms_[g].energy_kwh = s.gfms[g].soc_initial * s.gfms[g].e_max_kwh;
}

void IslandBalance::advance(const Topology& topo, const std::map<int, std::pair<double, double>>& meter,
                            const std::vector<double>& pv_available_kw,
                            const std::vector<double>& f_shift_hz, int dt_s) {
  std::map<int, double> net_p, net_q;  // by island
  for (const auto& h : s_.houses) {
    const int isl = topo.island(h.block);
    auto it = meter.find(h.id);
    if (isl < 0 || !topo.houseServed(h.id) || it == meter.end()) continue;
    net_p[isl] += it->second.first;
    net_q[isl] += it->second.second;
  }
  for (size_t i = 0; i < s_.pvs.size(); ++i) {
    const int isl = topo.island(s_.pvs[i].block);
    pvs_[i].available_kw = pv_available_kw[i];
    pvs_[i].p_kw = isl >= 0 ? pv_available_kw[i] : 0.0;
    if (isl >= 0) net_p[isl] -= pvs_[i].p_kw;
  }
  const int tg_island = topo.tgConnected() ? topo.island(s_.tg.block) : -1;
  tg_p_kw_ = tg_island >= 0 ? net_p[tg_island] : 0.0;
  std::map<int, double> rating;
  for (size_t g = 0; g < s_.gfms.size(); ++g) rating[topo.islandOfGfm(static_cast<int>(g))] += s_.gfms[g].s_rated_kva;
  for (size_t g = 0; g < s_.gfms.size(); ++g) {
    const auto& spec = s_.gfms[g];
    auto& st = gfms_[g];
    const int isl = topo.islandOfGfm(static_cast<int>(g));
    const double share = spec.s_rated_kva / rating[isl];
    const double prev_p = st.p_kw;
    const double prev_f = st.f_hz;
    st.f_shift_hz = g < f_shift_hz.size() ? f_shift_hz[g] : 0.0;
    if (isl == tg_island) {
      // Tied to the TG: the grid holds 60 Hz and takes the balance.
      st.p_kw = 0;
      st.q_kvar = 0;
      st.f_hz = 60.0;
    } else {
      st.p_kw = net_p[isl] * share;
      st.q_kvar = net_q[isl] * share;
      st.f_hz = 60.0 * (1.0 - st.p_kw / (spec.s_rated_kva * (spec.damping_pu + spec.droop_pu))) + st.f_shift_hz;
    }
    // Algebraic estimates of the step's transient until the VSG dynamics replace them:
    // initial RoCoF of the swing equation (RoCoF_frequency, in Hz/s) and the lower of the
    // two quasi-steady states (no overshoot).
    const double dp_pu = (st.p_kw - prev_p) / spec.s_rated_kva;
    st.rocof_hz_s = -60.0 * dp_pu / (2.0 * spec.inertia_h_s);
    st.nadir_hz = std::min(prev_f, st.f_hz);
    st.over_rating = std::hypot(st.p_kw, st.q_kvar) > spec.s_rated_kva + 1e-9;
    st.energy_kwh = std::max(0.0, st.energy_kwh - st.p_kw * dt_s / 3600.0);
  }
}

}  // namespace gei::gridsim
