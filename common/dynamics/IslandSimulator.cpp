#include "common/dynamics/IslandSimulator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>

#include "common/core/Error.h"
#include "common/dynamics/VsgAlgebra.h"

namespace gei::dynamics {
namespace {

void validateOptions(const IslandSimOptions& o) {
  auto need = [](bool ok, const std::string& msg) {
    if (!ok) throw InputError("IslandSimOptions: " + msg);
  };
  need(std::isfinite(o.duration_s) && o.duration_s > 0.0, "duration_s must be > 0");
  need(std::isfinite(o.dt_s) && o.dt_s > 0.0 && o.dt_s <= 0.01,
       "dt_s must be in (0, 0.01] s, got " + std::to_string(o.dt_s));
  need(std::isfinite(o.rocof_window_s) && o.rocof_window_s > 0.0, "rocof_window_s must be > 0");
  need(std::isfinite(o.trace_every_s) && o.trace_every_s >= 0.0, "trace_every_s must be >= 0");
  need(std::isfinite(o.f_nom_hz) && o.f_nom_hz > 0.0, "f_nom_hz must be > 0");
}

void validateGfms(const std::vector<GfmUnit>& gfms, bool tg_connected) {
  if (gfms.empty() && !tg_connected) {
    throw InputError("simulateIsland: an island without the TG needs at least one GFM");
  }
  for (const auto& g : gfms) {
    validate(g.params, "GFM '" + g.name + "'");
    if (!std::isfinite(g.p_set_kw) || !std::isfinite(g.f_shift_hz)) {
      throw InputError("GFM '" + g.name + "': p_set_kw and f_shift_hz must be finite");
    }
  }
}

// State vector layout: [dw, P_m (n), E (n, kWh), theta_deg, E_tg (kWh)].
class IslandOde {
 public:
  IslandOde(const std::vector<GfmUnit>& gfms, const IslandSimOptions& o)
      : gfms_(gfms), n_(static_cast<int>(gfms.size())), f_nom_(o.f_nom_hz), tg_(o.tg_connected) {
    for (const auto& g : gfms_) inertia_kws_ += 2.0 * g.params.inertia_h_s * g.params.s_rated_kva;
  }
  int size() const { return 2 * n_ + 3; }
  int pm(int i) const { return 1 + i; }
  int energy(int i) const { return 1 + n_ + i; }
  int theta() const { return 1 + 2 * n_; }
  int tgEnergy() const { return 2 + 2 * n_; }

  double dwDot(const Eigen::VectorXd& y, double load_kw) const {
    if (tg_) return 0.0;
    double sum = -load_kw;
    for (int i = 0; i < n_; ++i) sum += y[pm(i)] - dampingKw(i) * dwOf(y, i);
    return sum / inertia_kws_;
  }
  double pe(const Eigen::VectorXd& y, int i, double dw_dot) const {
    const auto& p = gfms_[static_cast<size_t>(i)].params;
    return y[pm(i)] - dampingKw(i) * dwOf(y, i) - 2.0 * p.inertia_h_s * p.s_rated_kva * dw_dot;
  }
  double tgKw(const Eigen::VectorXd& y, double load_kw) const {
    if (!tg_) return 0.0;
    double sum = load_kw;
    for (int i = 0; i < n_; ++i) sum -= pe(y, i, 0.0);
    return sum;
  }
  Eigen::VectorXd rhs(const Eigen::VectorXd& y, double load_kw) const {
    Eigen::VectorXd d(size());
    const double dw_dot = dwDot(y, load_kw);
    d[0] = dw_dot;
    for (int i = 0; i < n_; ++i) {
      const auto& g = gfms_[static_cast<size_t>(i)];
      d[pm(i)] = (g.p_set_kw - g.params.droop_pu * g.params.s_rated_kva * dwOf(y, i) - y[pm(i)]) /
                 g.params.governor_tau_s;
      d[energy(i)] = pe(y, i, dw_dot) / 3600.0;
    }
    d[theta()] = 360.0 * f_nom_ * y[0];
    d[tgEnergy()] = tgKw(y, load_kw) / 3600.0;
    return d;
  }

 private:
  double dampingKw(int i) const {
    const auto& p = gfms_[static_cast<size_t>(i)].params;
    return p.damping_pu * p.s_rated_kva;
  }
  double dwOf(const Eigen::VectorXd& y, int i) const {
    return y[0] - gfms_[static_cast<size_t>(i)].f_shift_hz / f_nom_;
  }

  const std::vector<GfmUnit>& gfms_;
  int n_;
  double f_nom_;
  bool tg_;
  double inertia_kws_ = 0.0;
};

double largerMagnitude(double a, double b) { return std::abs(b) > std::abs(a) ? b : a; }

}  // namespace

IslandState steadyState(const std::vector<GfmUnit>& gfms, double load_kw,
                        const IslandSimOptions& options) {
  validateOptions(options);
  validateGfms(gfms, options.tg_connected);
  const double f_nom = options.f_nom_hz;
  IslandState s;
  s.f_hz = options.tg_connected ? f_nom : mergedQssFrequencyHz(gfms, load_kw, nullptr, f_nom);
  const double dw = (s.f_hz - f_nom) / f_nom;
  for (const auto& g : gfms) {
    s.p_m_kw.push_back(g.p_set_kw -
                       g.params.droop_pu * g.params.s_rated_kva * (dw - g.f_shift_hz / f_nom));
  }
  return s;
}

IslandState mergeStates(const std::vector<GfmUnit>& gfms_a, const IslandState& a,
                        const std::vector<GfmUnit>& gfms_b, const IslandState& b) {
  auto inertia = [](const std::vector<GfmUnit>& gfms) {
    double m = 0.0;
    for (const auto& g : gfms) m += g.params.inertia_h_s * g.params.s_rated_kva;
    return m;
  };
  const double ma = inertia(gfms_a), mb = inertia(gfms_b);
  if (ma + mb <= 0.0) throw InputError("mergeStates: the merged island has no GFM inertia");
  IslandState s;
  s.f_hz = (ma * a.f_hz + mb * b.f_hz) / (ma + mb);
  s.p_m_kw = a.p_m_kw;
  s.p_m_kw.insert(s.p_m_kw.end(), b.p_m_kw.begin(), b.p_m_kw.end());
  return s;
}

IslandSimResult simulateIsland(const std::vector<GfmUnit>& gfms, const IslandState& initial,
                               const std::vector<LoadStep>& schedule,
                               const IslandSimOptions& options) {
  validateOptions(options);
  validateGfms(gfms, options.tg_connected);
  if (initial.p_m_kw.size() != gfms.size()) {
    throw InputError("simulateIsland: initial state has " + std::to_string(initial.p_m_kw.size()) +
                     " GFM powers, expected " + std::to_string(gfms.size()));
  }
  if (schedule.empty() || schedule.front().t_s != 0.0) {
    throw InputError("simulateIsland: the load schedule must start at t_s = 0");
  }
  for (size_t k = 0; k < schedule.size(); ++k) {
    const auto& s = schedule[k];
    if (!std::isfinite(s.t_s) || !std::isfinite(s.load_kw) || s.t_s > options.duration_s ||
        (k > 0 && s.t_s < schedule[k - 1].t_s)) {
      throw InputError("simulateIsland: load step " + std::to_string(k) +
                       " must have finite values, a time in [0, duration_s] and be sorted");
    }
  }

  const double f_nom = options.f_nom_hz;
  const auto n_steps = static_cast<long>(std::ceil(options.duration_s / options.dt_s - 1e-9));
  const double dt = options.duration_s / static_cast<double>(n_steps);
  const int n = static_cast<int>(gfms.size());
  IslandOde ode(gfms, options);

  Eigen::VectorXd y = Eigen::VectorXd::Zero(ode.size());
  y[0] = options.tg_connected ? 0.0 : (initial.f_hz - f_nom) / f_nom;
  for (int i = 0; i < n; ++i) y[ode.pm(i)] = initial.p_m_kw[static_cast<size_t>(i)];

  IslandSimResult r;
  r.f_start_hz = initial.f_hz;  // before the t = 0 step (and before a TG join)
  r.f_min_hz = r.f_max_hz = f_nom * (1.0 + y[0]);
  r.gfms.resize(gfms.size());
  for (int i = 0; i < n; ++i)
    r.gfms[static_cast<size_t>(i)].name = gfms[static_cast<size_t>(i)].name;

  const long window = std::max(1L, std::lround(options.rocof_window_s / dt));
  std::deque<double> f_hist;  // the last `window` + 1 grid frequencies
  const long trace_every =
      options.trace_every_s > 0.0 ? std::max(1L, std::lround(options.trace_every_s / dt)) : 0;

  size_t next_event = 0;
  double load_kw = schedule.front().load_kw;
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * dt;
    while (next_event < schedule.size() && schedule[next_event].t_s <= t + 1e-9 * dt) {
      load_kw = schedule[next_event++].load_kw;
    }
    // Observe the state at this grid instant (after any step taking effect here).
    const double dw_dot = ode.dwDot(y, load_kw);
    const double f = f_nom * (1.0 + y[0]);
    if (!std::isfinite(f) || !y.allFinite()) {
      r.status = SimStatus::kDiverged;
      r.message = "non-finite state at t = " + std::to_string(t) + " s";
      return r;
    }
    r.rocof_max_hz_s = largerMagnitude(r.rocof_max_hz_s, f_nom * dw_dot);
    if (f < r.f_min_hz) r.f_min_hz = f, r.t_f_min_s = t;
    if (f > r.f_max_hz) r.f_max_hz = f, r.t_f_max_s = t;
    f_hist.push_back(f);
    if (static_cast<long>(f_hist.size()) > window + 1) f_hist.pop_front();
    if (static_cast<long>(f_hist.size()) == window + 1) {
      r.rocof_window_hz_s =
          largerMagnitude(r.rocof_window_hz_s, (f_hist.back() - f_hist.front()) / (window * dt));
    }
    std::vector<double> pe(gfms.size());
    for (int i = 0; i < n; ++i) {
      const double p = ode.pe(y, i, dw_dot);
      pe[static_cast<size_t>(i)] = p;
      auto& g = r.gfms[static_cast<size_t>(i)];
      if (k == 0) g.p_start_kw = g.p_min_kw = g.p_max_kw = p;
      g.p_min_kw = std::min(g.p_min_kw, p);
      g.p_max_kw = std::max(g.p_max_kw, p);
      g.p_end_kw = p;
    }
    if (trace_every > 0 && k % trace_every == 0) {
      r.trace.push_back({t, f, f_nom * dw_dot, y[ode.theta()], pe});
    }
    if (k == n_steps) {
      r.tg_p_end_kw = ode.tgKw(y, load_kw);
      break;
    }
    const Eigen::VectorXd k1 = ode.rhs(y, load_kw);
    const Eigen::VectorXd k2 = ode.rhs(y + 0.5 * dt * k1, load_kw);
    const Eigen::VectorXd k3 = ode.rhs(y + 0.5 * dt * k2, load_kw);
    const Eigen::VectorXd k4 = ode.rhs(y + dt * k3, load_kw);
    y += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }

  r.f_end_hz = f_nom * (1.0 + y[0]);
  r.phase_advance_deg = y[ode.theta()];
  r.tg_energy_kwh = y[ode.tgEnergy()];
  r.final_state.f_hz = r.f_end_hz;
  for (int i = 0; i < n; ++i) {
    r.gfms[static_cast<size_t>(i)].energy_kwh = y[ode.energy(i)];
    r.final_state.p_m_kw.push_back(y[ode.pm(i)]);
  }
  return r;
}

}  // namespace gei::dynamics
