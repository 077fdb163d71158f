#include "grid_sim/physics/FeederPhysics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <exception>
#include <set>

#include "common/core/Error.h"
#include "common/feeder/DssParser.h"
#include "common/dynamics/IslandSimulator.h"
#include "common/dynamics/VsgAlgebra.h"
#include "common/dynamics/VsgResponse.h"
#include "grid_sim/interlocks/SourceInterlock.h"
#include "grid_sim/interlocks/SwitchInterlock.h"

namespace gei::physics {

using dynamics::GfmUnit;
using dynamics::IslandSimOptions;
using dynamics::IslandState;
using gridsim::Topology;

namespace {

constexpr double kNomHz = dynamics::kNominalFrequencyHz;
constexpr double kEps = 1e-9;
const std::string kTgSource = "TG";

double wrapDeg(double a) { return interlocks::wrapAngleDeg(a); }

GfmUnit unitOf(const scenario::GfmSpec& g, double f_shift_hz) {
  GfmUnit u;
  u.name = g.name;
  u.params = {g.s_rated_kva, g.inertia_h_s, g.damping_pu, g.droop_pu, g.governor_tau_s};
  u.f_shift_hz = f_shift_hz;
  return u;
}

double inertiaKws(const scenario::GfmSpec& g) { return g.inertia_h_s * g.s_rated_kva; }

std::string injectionId(const scenario::GfmSpec& g) { return "GFM " + g.name; }

}  // namespace

ViolationCounts& ViolationCounts::operator+=(const ViolationCounts& o) {
  voltage += o.voltage;
  gfm_rating += o.gfm_rating;
  frequency += o.frequency;
  rocof += o.rocof;
  qss += o.qss;
  nadir += o.nadir;
  soc += o.soc;
  return *this;
}

FeederPhysics::FeederPhysics(const scenario::Scenario& s, feeder::FeederModel feeder, PhysicsOptions options)
    : s_(s), opt_(options), net_(std::move(feeder)), gfm_(s.gfms.size()) {
  for (const auto& w : s_.switches) {
    if (net_.feeder().lineIndex(w.name) < 0)
      throw InputError(s_.source_file + ": switch " + w.name + " is not a line of the feeder " +
                       net_.feeder().name);
  }
  for (const auto& g : s_.gfms) net_.feeder().bus(g.bus);  // throws if absent
  for (const auto& p : s_.pvs) net_.feeder().bus(p.bus);
  for (const auto& h : s_.houses) net_.feeder().bus(h.bus);
  for (size_t g = 0; g < gfm_.size(); ++g) {
    gfm_[g].energy_kwh = s_.gfms[g].soc_initial * s_.gfms[g].e_max_kwh;
    gfm_[g].group = static_cast<int>(g);  // black start: each GFM alone, at no load, 60 Hz
  }
  net_.setAllFeederLoads(false);
  for (const auto& c : net_.feeder().capacitors) net_.setCapacitor(c.name, opt_.capacitors_in_service);
}

FeederPhysics FeederPhysics::fromScenario(const scenario::Scenario& s, PhysicsOptions options) {
  return FeederPhysics(s, feeder::loadDss(s.feeder_file), options);
}

std::optional<double> FeederPhysics::voltagePu(const std::string& bus, int phase) const {
  auto it = last_v_.find({feeder::toLower(bus), phase});
  if (it == last_v_.end()) return std::nullopt;
  return it->second.first;
}

// ---------------------------------------------------------------------------------------
// Synchronism check

FeederPhysics::SideView FeederPhysics::side(int block, const std::string& bus, const Topology& topo) const {
  SideView v;
  const int isl = topo.island(block);
  const bool with_tg = topo.tgAvailable() && topo.island(s_.tg.block) == isl;
  double m = 0, mf = 0;
  int slack = -1;
  for (size_t g = 0; g < s_.gfms.size(); ++g) {
    if (topo.islandOfGfm(static_cast<int>(g)) != isl) continue;
    m += inertiaKws(s_.gfms[g]);
    mf += inertiaKws(s_.gfms[g]) * gfm_[g].f_hz;
    if (slack < 0 || s_.gfms[g].s_rated_kva > s_.gfms[slack].s_rated_kva) slack = static_cast<int>(g);
  }
  v.f_hz = with_tg || m <= 0 ? kNomHz : mf / m;
  if (const auto it = settled_f_hz_.find(isl); !with_tg && it != settled_f_hz_.end()) v.f_hz = it->second;
  const auto& b = net_.feeder().bus(bus);
  const int phase = b.phases.empty() ? 1 : b.phases.front();
  if (auto it = last_v_.find({feeder::toLower(bus), phase}); it != last_v_.end()) {
    v.v_pu = it->second.first;
    v.angle_deg = it->second.second;
  } else if (with_tg) {  // no AC solution there yet: the source's own set point
    v.v_pu = net_.feeder().source.pu;
    v.angle_deg = 0;
  } else if (slack >= 0) {
    v.v_pu = s_.gfms[slack].v_ref_pu;
    v.angle_deg = gfm_[slack].phase_deg;
  }
  return v;
}

std::string FeederPhysics::syncCheck(int i, const Topology& topo) const {
  if (i < 0 || i >= static_cast<int>(s_.switches.size())) return "unknown switch index " + std::to_string(i);
  const auto& w = s_.switches[i];
  auto sideState = [&](int block, const std::string& bus) {
    interlocks::SideState st;
    st.name = s_.blocks[block].name;
    st.energized = topo.blockEnergized(block);
    if (st.energized) {
      const auto v = side(block, bus, topo);
      st.f_hz = v.f_hz;
      st.v_pu = v.v_pu;
      st.angle_deg = v.angle_deg;
    }
    return st;
  };
  const auto a = sideState(w.block_a, w.from_bus);
  const auto b = sideState(w.block_b, w.to_bus);
  interlocks::InterlockDecision d;
  if (w.type == scenario::SwitchType::kEsw) {
    d = interlocks::checkEswClose(w.name, a, b);
  } else {
    interlocks::SyncLimits lim;
    lim.frequency_hz = s_.synchronism.frequency_hz;
    lim.voltage_pct = s_.synchronism.voltage_pct;
    lim.angle_deg = s_.synchronism.angle_deg;
    lim.assist_slip_hz = std::min(opt_.assist_slip_hz, 0.5 * lim.frequency_hz);
    d = interlocks::checkSswClose(w.name, a, b, lim, s_.dt_s);
  }
  return d.accepted() ? std::string{} : d.reason;
}

void FeederPhysics::settleForSync(const Topology& topo, const std::map<int, std::pair<double, double>>& meter,
                                  const std::vector<double>& pv_available_kw, const std::vector<double>& f_shift_hz) {
  settled_f_hz_.clear();
  std::map<int, double> load_kw;
  for (const auto& h : s_.houses) {
    const int isl = topo.island(h.block);
    const auto it = meter.find(h.id);
    if (isl >= 0 && topo.houseServed(h.id) && it != meter.end()) load_kw[isl] += it->second.first;
  }
  for (size_t i = 0; i < s_.pvs.size() && i < pv_available_kw.size(); ++i) {
    const int isl = topo.island(s_.pvs[i].block);
    if (isl >= 0 && std::isfinite(pv_available_kw[i])) load_kw[isl] -= std::max(0.0, pv_available_kw[i]);
  }
  std::map<int, std::vector<GfmUnit>> units;
  for (size_t g = 0; g < s_.gfms.size(); ++g) {
    const double shift = g < f_shift_hz.size() && std::isfinite(f_shift_hz[g]) ? f_shift_hz[g] : 0.0;
    units[topo.islandOfGfm(static_cast<int>(g))].push_back(unitOf(s_.gfms[g], shift));
  }
  for (const auto& [isl, u] : units)
    if (isl >= 0) settled_f_hz_[isl] = dynamics::mergedQssFrequencyHz(u, load_kw[isl]);
}

// ---------------------------------------------------------------------------------------
// One interval

void FeederPhysics::configureNetwork(const Topology& topo) {
  for (size_t i = 0; i < s_.switches.size(); ++i) {
    const auto& w = s_.switches[i];
    const bool touches_tg = w.block_a == s_.tg.block || w.block_b == s_.tg.block;
    // A tie to an unavailable TG carries nothing (as in Topology).
    net_.setSwitch(w.name, topo.switchClosed(static_cast<int>(i)) && (!touches_tg || topo.tgAvailable()));
  }
}

const StepPhysics& FeederPhysics::advance(const Topology& topo,
                                          const std::map<int, std::pair<double, double>>& meter,
                                          const std::vector<double>& pv_available_kw,
                                          const std::vector<double>& f_shift_hz, int dt_s) {
  StepPhysics out;
  settled_f_hz_.clear();
  const auto& feeder = net_.feeder();
  const int n_gfm = static_cast<int>(s_.gfms.size());
  const bool tg_connected = topo.tgConnected();
  const int tg_island = topo.tgAvailable() ? topo.island(s_.tg.block) : -1;
  const auto shiftOf = [&](int g) {
    return g < static_cast<int>(f_shift_hz.size()) && std::isfinite(f_shift_hz[g]) ? f_shift_hz[g] : 0.0;
  };

  // Islands holding GFMs, members ordered by their previous island (merge order).
  struct IslandRun {
    int island = -1;
    bool tg = false;
    std::vector<int> members;  // GFM indices, in the unit order of `units`
    std::vector<GfmUnit> units;
    IslandState state;
    double phase_deg = 0;
    int slack = -1;  // GFM index of the voltage source (GFM islands)
    double load_est_kw = 0, demand_kw = 0, q_total_kvar = 0;
    dynamics::IslandSimResult sim;
    bool sim_ok = false;
  };
  std::map<int, IslandRun> runs;
  for (int g = 0; g < n_gfm; ++g)
    if (topo.islandOfGfm(g) >= 0) runs[topo.islandOfGfm(g)].members.push_back(g);  // a tripped GFM is out
  for (auto& [isl, run] : runs) {
    run.island = isl;
    run.tg = tg_connected && isl == tg_island;
    std::set<int> groups;
    for (int g : run.members) groups.insert(gfm_[g].group);
    std::vector<int> ordered;
    double m_acc = 0;
    bool first = true;
    for (int grp : groups) {
      std::vector<GfmUnit> units;
      IslandState st;
      double m = 0, phase = 0;
      for (int g : run.members) {
        if (gfm_[g].group != grp) continue;
        ordered.push_back(g);
        units.push_back(unitOf(s_.gfms[g], shiftOf(g)));
        st.f_hz = gfm_[g].f_hz;
        st.p_m_kw.push_back(gfm_[g].p_m_kw);
        m += inertiaKws(s_.gfms[g]);
        phase = gfm_[g].phase_deg;
      }
      if (first) {
        run.units = units;
        run.state = st;
        run.phase_deg = phase;
        first = false;
      } else {
        run.state = dynamics::mergeStates(run.units, run.state, units, st);
        run.units.insert(run.units.end(), units.begin(), units.end());
        run.phase_deg = wrapDeg(run.phase_deg + wrapDeg(phase - run.phase_deg) * m / (m_acc + m));
      }
      m_acc += m;
    }
    run.members = ordered;
    if (run.tg) run.phase_deg = 0;
    for (int g : run.members)
      if (run.slack < 0 || s_.gfms[g].s_rated_kva > s_.gfms[run.slack].s_rated_kva) run.slack = g;
  }

  // Injections: served houses and PVs in energized blocks (one id per node: an id holds
  // one injection in PowerFlowNetwork).
  net_.clearPowerInjections();
  std::map<int, double> est_by_island;
  for (const auto& h : s_.houses) {
    const int isl = topo.island(h.block);
    auto it = meter.find(h.id);
    if (isl < 0 || !topo.houseServed(h.id) || it == meter.end() || h.phases.empty()) continue;
    const double n = static_cast<double>(h.phases.size());
    for (int ph : h.phases)
      net_.setPowerInjection("house " + std::to_string(h.id) + "." + std::to_string(ph), h.bus, ph, -it->second.first / n,
                             -it->second.second / n);
    est_by_island[isl] += it->second.first;
  }
  out.pv_kw.assign(s_.pvs.size(), 0.0);
  for (size_t i = 0; i < s_.pvs.size(); ++i) {
    const auto& pv = s_.pvs[i];
    const int isl = topo.island(pv.block);
    if (isl < 0 || i >= pv_available_kw.size() || !std::isfinite(pv_available_kw[i])) continue;
    const double p = std::max(0.0, pv_available_kw[i]);
    out.pv_kw[i] = p;
    const auto& phases = feeder.bus(pv.bus).phases;
    for (int ph : phases)
      net_.setPowerInjection(pv.name + "." + std::to_string(ph), pv.bus, ph, p / static_cast<double>(phases.size()), 0.0);
    est_by_island[isl] -= p;
  }

  // Sources and the first solution with the GFMs' algebraic shares.
  configureNetwork(topo);
  std::vector<powerflow::VoltageSource> sources;
  if (tg_island >= 0) sources.push_back({kTgSource, feeder.source.bus, feeder.source.pu, 0.0});
  for (auto& [isl, run] : runs) {
    run.load_est_kw = est_by_island[isl];
    if (!run.tg)
      sources.push_back({s_.gfms[run.slack].name, s_.gfms[run.slack].bus, s_.gfms[run.slack].v_ref_pu,
                         run.phase_deg});
  }
  net_.setSources(sources);
  auto setGfmInjection = [&](int g, double p_kw, double q_kvar) {
    const auto& phases = feeder.bus(s_.gfms[g].bus).phases;
    const double n = static_cast<double>(phases.size());
    for (int ph : phases) net_.setPowerInjection(injectionId(s_.gfms[g]) + "." + std::to_string(ph), s_.gfms[g].bus, ph, p_kw / n, q_kvar / n);
  };
  for (auto& [isl, run] : runs) {
    std::vector<double> share;
    if (!run.tg) dynamics::mergedQssFrequencyHz(run.units, run.load_est_kw, &share);
    for (size_t j = 0; j < run.members.size(); ++j) {
      const int g = run.members[j];
      if (g == run.slack && !run.tg) continue;
      setGfmInjection(g, run.tg ? gfm_[g].p_end_kw : share[j], 0.0);
    }
  }
  auto solve = [&]() {
    try {
      return net_.solve(opt_.powerflow);
    } catch (const std::exception& e) {
      powerflow::PowerFlowResult r;
      r.status = powerflow::PowerFlowStatus::NotConverged;
      r.message = std::string("power flow threw: ") + e.what();
      return r;
    }
  };
  const auto first = solve();
  auto sourceKva = [](const powerflow::PowerFlowResult& r, const std::string& name) {
    const auto* src = r.source(name);
    return src != nullptr ? src->total_kva : powerflow::Complex{};
  };
  for (auto& [isl, run] : runs) {
    run.demand_kw = run.load_est_kw;
    if (!first.converged()) continue;
    // The island's total source power: the slack (or the TG) plus the injecting GFMs.
    const auto slack_kva = sourceKva(first, run.tg ? kTgSource : s_.gfms[run.slack].name);
    double p = slack_kva.real();
    for (size_t j = 0; j < run.members.size(); ++j) {
      const int g = run.members[j];
      if (g == run.slack && !run.tg) continue;
      std::vector<double> share;
      if (!run.tg) dynamics::mergedQssFrequencyHz(run.units, run.load_est_kw, &share);
      p += run.tg ? gfm_[g].p_end_kw : share[j];
    }
    run.demand_kw = p;
    run.q_total_kvar = slack_kva.imag();
  }

  // The dynamics of each island over the interval.
  for (auto& [isl, run] : runs) {
    IslandSimOptions o;
    o.duration_s = dt_s;
    o.dt_s = opt_.sim_dt_s;
    o.tg_connected = run.tg;
    try {
      run.sim = dynamics::simulateIsland(run.units, run.state, {{0.0, run.demand_kw}}, o);
      run.sim_ok = run.sim.status == dynamics::SimStatus::kOk;
      if (!run.sim_ok) out.notes.push_back("island " + std::to_string(isl) + " dynamics: " + run.sim.message);
    } catch (const std::exception& e) {
      out.notes.push_back("island " + std::to_string(isl) + " dynamics refused: " + e.what());
    }
    if (!run.sim_ok) {  // fall back to the algebraic steady state, said in notes
      const auto ss = dynamics::steadyState(run.units, run.demand_kw, o);
      std::vector<double> share;
      if (!run.tg) dynamics::mergedQssFrequencyHz(run.units, run.demand_kw, &share);
      run.sim = {};
      run.sim.f_start_hz = run.state.f_hz;
      run.sim.f_min_hz = std::min(run.state.f_hz, ss.f_hz);
      run.sim.f_max_hz = std::max(run.state.f_hz, ss.f_hz);
      run.sim.f_end_hz = ss.f_hz;
      run.sim.final_state = ss;
      run.sim.phase_advance_deg = 360.0 * (ss.f_hz - kNomHz) * dt_s;
      for (size_t j = 0; j < run.units.size(); ++j) {
        dynamics::GfmSummary gs;
        gs.name = run.units[j].name;
        gs.p_end_kw = run.tg ? ss.p_m_kw[j] : share[j];
        gs.energy_kwh = gs.p_end_kw * dt_s / 3600.0;
        run.sim.gfms.push_back(gs);
      }
    }
  }

  // The final solution with the simulated GFM outputs. Beside the TG a GFM follows (a
  // balanced P injection). In an island of several GFMs the largest forms the voltage and
  // every GFM takes each phase's load in proportion to its rating (the per-phase droop
  // of four-wire GFM inverters): the others are per-phase injections of
  // that share of the island's per-phase supply, refined over a few solutions since the
  // losses move with them. The MILP's per-phase cap on every GFM then holds for each.
  struct Follower {
    int g = -1;
    double share = 0;      // of the island's P and Q, by rating
    std::string slack;     // the island's voltage-forming GFM
  };
  std::vector<Follower> followers;
  std::map<std::pair<int, int>, powerflow::Complex> follower_kva, follower_next;  // (gfm, phase)
  for (auto& [isl, run] : runs) {
    double s_total = 0;
    for (int g : run.members) s_total += s_.gfms[g].s_rated_kva;
    for (size_t j = 0; j < run.members.size(); ++j) {
      const int g = run.members[j];
      if (run.tg) {
        setGfmInjection(g, run.sim.gfms[j].p_end_kw, 0.0);
      } else if (g != run.slack) {
        const double q = run.q_total_kvar * s_.gfms[g].s_rated_kva / s_total;
        setGfmInjection(g, run.sim.gfms[j].p_end_kw, q);
        const auto& phases = feeder.bus(s_.gfms[g].bus).phases;
        for (int ph : phases)
          follower_kva[{g, ph}] = powerflow::Complex(run.sim.gfms[j].p_end_kw, q) / static_cast<double>(phases.size());
        // Droops scale with ratings, so the VSG dynamics split P by rating too.
        const double share = s_.gfms[g].s_rated_kva / s_total;
        followers.push_back({g, share, s_.gfms[run.slack].name});
      }
    }
  }
  auto pf = solve();
  for (int it = 0; it < opt_.follower_iterations && !followers.empty() && pf.converged(); ++it) {
    double worst = 0;
    for (const auto& f : followers) {
      const auto* src = pf.source(f.slack);
      if (src == nullptr) continue;
      // The island's per-phase supply: the slack's plus every follower's injection.
      std::array<powerflow::Complex, 3> supply{};
      for (size_t k = 0; k < src->phases.size() && k < src->s_kva.size(); ++k)
        if (src->phases[k] >= 1 && src->phases[k] <= 3) supply[static_cast<size_t>(src->phases[k] - 1)] += src->s_kva[k];
      for (const auto& o : followers)
        if (o.slack == f.slack)
          for (int ph = 1; ph <= 3; ++ph) supply[static_cast<size_t>(ph - 1)] += follower_kva[{o.g, ph}];
      for (int ph : feeder.bus(s_.gfms[f.g].bus).phases) {
        const auto& t = supply[static_cast<size_t>(ph - 1)];
        const powerflow::Complex want = f.share * t;
        worst = std::max(worst, std::abs(want - follower_kva[{f.g, ph}]));
        follower_next[{f.g, ph}] = want;
      }
    }
    for (const auto& [key, v] : follower_next) {
      follower_kva[key] = v;
      net_.setPowerInjection(injectionId(s_.gfms[key.first]) + "." + std::to_string(key.second), s_.gfms[key.first].bus,
                             key.second, v.real(), v.imag());
    }
    follower_next.clear();
    pf = solve();
    if (worst < opt_.follower_tolerance_kva) break;
  }
  out.ac_converged = pf.converged();
  out.ac_iterations = pf.iterations;
  last_v_.clear();
  if (!pf.converged()) {
    ++ac_failures_;
    out.ac_message = std::string("AC power flow ") + powerflow::toString(pf.status) + " after " +
                     std::to_string(pf.iterations) + " iterations (largest mismatch " +
                     std::to_string(pf.max_mismatch_kva) + " kVA)" + (pf.message.empty() ? "" : ": " + pf.message) +
                     "; voltages of this step are not reported, GFM powers are the dynamics' values";
  } else {
    out.loss_kw = pf.loss_kva.real();
    const auto tg = sourceKva(pf, kTgSource);
    out.tg_p_kw = tg.real();
    out.tg_q_kvar = tg.imag();
    bool any = false;
    for (const auto& nv : pf.nodes) {
      const int b = s_.blockOfBus(nv.bus);
      // Buses outside the scenario's blocks (the TG's source bus) belong to the TG.
      const bool live = b >= 0 ? topo.blockEnergized(b) : tg_island >= 0;
      if (!live) continue;
      NodePhysics n{nv.bus, nv.phase, std::abs(nv.v_pu), std::arg(nv.v_pu) * 180.0 / std::numbers::pi};
      last_v_[{feeder::toLower(nv.bus), nv.phase}] = {n.v_pu, n.angle_deg};
      if (n.v_pu < s_.limits.voltage_min_pu - kEps || n.v_pu > s_.limits.voltage_max_pu + kEps)
        ++out.violations.voltage;
      out.v_min_pu = any ? std::min(out.v_min_pu, n.v_pu) : n.v_pu;
      out.v_max_pu = any ? std::max(out.v_max_pu, n.v_pu) : n.v_pu;
      any = true;
      out.voltages.push_back(std::move(n));
    }
  }

  // Per-GFM results and the carried state.
  out.gfms.resize(s_.gfms.size());
  const auto& lim = s_.limits;
  for (auto& [isl, run] : runs) {
    const int group = *std::min_element(run.members.begin(), run.members.end());
    for (size_t j = 0; j < run.members.size(); ++j) {
      const int g = run.members[j];
      const auto& spec = s_.gfms[g];
      const auto& params = run.units[j].params;
      const auto& sim = run.sim;
      const auto& gs = sim.gfms[j];
      auto& r = out.gfms[g];
      auto& c = gfm_[g];
      r.name = spec.name;
      r.island = isl;
      r.tg_tied = run.tg;
      r.f_shift_hz = run.units[j].f_shift_hz;
      r.f_start_hz = run.tg ? kNomHz : sim.f_start_hz;
      r.f_hz = sim.f_end_hz;
      r.f_min_hz = sim.f_min_hz;
      r.f_max_hz = sim.f_max_hz;
      r.delivered_kwh = gs.energy_kwh;
      c.energy_kwh -= gs.energy_kwh;
      r.energy_kwh = c.energy_kwh;
      r.soc = spec.e_max_kwh > 0 ? c.energy_kwh / spec.e_max_kwh : 0.0;
      r.dp_kw = gs.p_end_kw - c.p_end_kw;
      r.shift_step_hz = r.f_shift_hz - c.f_shift_hz;
      r.sim_nadir_hz = r.dp_kw >= 0 ? sim.f_min_hz : sim.f_max_hz;
      r.sim_rocof_hz_s = sim.rocof_max_hz_s;
      r.sim_rocof_window_hz_s = sim.rocof_window_hz_s;
      r.sim_qss_hz = sim.f_end_hz;
      if (run.tg) {
        r.pred_nadir_hz = r.pred_qss_hz = kNomHz;
        r.pred_rocof_hz_s = 0;
      } else {
        // The MPC's closed form for the load step and the shift together (VsgResponse.h).
        const dynamics::VsgResponse predicted(params, r.dp_kw, r.shift_step_hz);
        r.pred_rocof_hz_s = predicted.peakRateHzPerS();
        const double lo = predicted.lowestHz(), hi = predicted.highestHz();
        r.pred_nadir_hz = r.f_start_hz + (std::abs(lo) >= std::abs(hi) ? lo : hi);
        r.pred_qss_hz = dynamics::mergedQssFrequencyHz(run.units, run.demand_kw);
        // The simulated extreme on the side the combined step goes.
        r.sim_nadir_hz = r.pred_nadir_hz <= r.f_start_hz ? sim.f_min_hz : sim.f_max_hz;
      }
      // Powers from the network solution.
      std::array<double, 3> p_ph{}, q_ph{};
      if (pf.converged() && g == run.slack && !run.tg) {
        const auto* src = pf.source(spec.name);
        if (src != nullptr) {
          r.p_kw = src->total_kva.real();
          r.q_kvar = src->total_kva.imag();
          for (size_t k = 0; k < src->phases.size() && k < src->s_kva.size(); ++k) {
            const int ph = src->phases[k];
            if (ph >= 1 && ph <= 3) p_ph[ph - 1] = src->s_kva[k].real(), q_ph[ph - 1] = src->s_kva[k].imag();
          }
        }
      } else if (pf.converged() && !run.tg && follower_kva.count({g, feeder.bus(spec.bus).phases.front()})) {
        r.p_kw = r.q_kvar = 0;
        for (int ph : feeder.bus(spec.bus).phases) {
          const auto v = follower_kva[{g, ph}];
          p_ph[static_cast<size_t>(ph - 1)] = v.real();
          q_ph[static_cast<size_t>(ph - 1)] = v.imag();
          r.p_kw += v.real();
          r.q_kvar += v.imag();
        }
      } else {
        r.p_kw = gs.p_end_kw;
        r.q_kvar = 0.0;
        p_ph.fill(r.p_kw / 3.0);
        q_ph.fill(0.0);
      }
      r.p_phase_kw = p_ph;
      r.q_phase_kvar = q_ph;
      const auto rating = interlocks::checkGfmRating(spec.name, p_ph, q_ph, spec.s_rated_kva);
      r.over_rating = !rating.accepted();
      if (r.over_rating) r.rating_reason = rating.reason;
      // Limit checks.
      auto& v = out.violations;
      if (r.over_rating) ++v.gfm_rating;
      if (!run.tg) {
        if (r.f_min_hz < lim.frequency_min_hz - kEps || r.f_max_hz > lim.frequency_max_hz + kEps) ++v.frequency;
        if (std::abs(r.sim_rocof_hz_s) > lim.rocof_hz_per_s + kEps) ++v.rocof;
        if (std::abs(r.sim_qss_hz - kNomHz) > lim.qss_max_deviation_hz + kEps) ++v.qss;
        if (std::abs(r.sim_nadir_hz - r.f_start_hz) > lim.nadir_max_deviation_hz + kEps) ++v.nadir;
      }
      if (r.soc < spec.soc_min - kEps || r.soc > 1.0 + kEps) ++v.soc;
      // Carried to the next interval.
      c.f_hz = sim.f_end_hz;
      c.p_m_kw = sim.final_state.p_m_kw.size() > j ? sim.final_state.p_m_kw[j] : gs.p_end_kw;
      c.p_end_kw = gs.p_end_kw;
      c.f_shift_hz = r.f_shift_hz;
      c.phase_deg = run.tg ? 0.0 : wrapDeg(run.phase_deg + sim.phase_advance_deg);
      c.group = group;
      c.tg_tied = run.tg;
    }
  }
  if (!pf.converged()) {
    // The TG's output from the dynamics when the network solution failed.
    for (auto& [isl, run] : runs)
      if (run.tg) out.tg_p_kw = run.sim.tg_p_end_kw;
  }
  last_ = std::move(out);
  return last_;
}

}  // namespace gei::physics
