#include "grid_sim/physics/FeederPhysics.h"

#include <stdexcept>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <exception>
#include <set>
#include <tuple>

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

powerflow::Complex sourceKva(const powerflow::PowerFlowResult& r, const std::string& name) {
  const auto* src = r.source(name);
  return src != nullptr ? src->total_kva : powerflow::Complex{};
}

// What the sources of the island of source `name` supply beyond the metered houses and
// the PVs (kW): the network's losses, which the MPC's lossless LinDist3Flow leaves out.
double islandLossKw(const powerflow::PowerFlowResult& r, const std::string& name) {
  const auto* src = r.source(name);
  if (src == nullptr || src->island < 0 || src->island >= static_cast<int>(r.islands.size())) return 0.0;
  const auto& isl = r.islands[static_cast<size_t>(src->island)];
  return isl.source_kva.real() + isl.injection_kva.real();
}

// The synchronizer's sampling of the two islands' trajectories.
constexpr double kSyncSampleS = 0.01;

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

void FeederPhysics::setGfmInjection(int g, double p_kw, double q_kvar) {
  const auto& phases = net_.feeder().bus(s_.gfms[g].bus).phases;
  const double n = static_cast<double>(phases.size());
  for (int ph : phases)
    net_.setPowerInjection(injectionId(s_.gfms[g]) + "." + std::to_string(ph), s_.gfms[g].bus, ph, p_kw / n, q_kvar / n);
}

powerflow::PowerFlowResult FeederPhysics::solvePowerFlow() {
  try {
    return net_.solve(opt_.powerflow);
  } catch (const std::exception& e) {
    powerflow::PowerFlowResult r;
    r.status = powerflow::PowerFlowStatus::NotConverged;
    r.message = std::string("power flow threw: ") + e.what();
    return r;
  }
}

double FeederPhysics::terminalOffsetDeg(const std::string& bus, const IslandRun* run) const {
  const auto& b = net_.feeder().bus(bus);
  const int phase = b.phases.empty() ? 1 : b.phases.front();
  const auto at = last_v_.find({feeder::toLower(bus), phase});
  if (at == last_v_.end()) return 0.0;
  if (run == nullptr || run->tg) return at->second.second;  // the TG is the reference, angle 0
  const auto ref = last_v_.find({feeder::toLower(s_.gfms[run->slack].bus), phase});
  return ref == last_v_.end() ? 0.0 : wrapDeg(at->second.second - ref->second.second);
}

std::vector<SyncOutcome> FeederPhysics::synchronize(Topology& topo, const std::vector<std::string>& names,
                                                    const std::map<int, std::pair<double, double>>& meter,
                                                    const std::vector<double>& pv_available_kw,
                                                    const std::vector<double>& f_shift_hz, int dt_s) {
  std::vector<SyncOutcome> outcomes;
  pending_.reset();
  if (names.empty()) return outcomes;
  StepPhysics scratch;
  // The islands before any close, with their AC demands: each runs apart until tied.
  const auto runs = startIslands(topo, meter, pv_available_kw, f_shift_hz, scratch);
  IslandSimOptions o;
  o.dt_s = opt_.sim_dt_s;
  auto islands = std::make_unique<IntervalIslands>(dt_s, o);
  std::map<int, int> piece_of_island;
  for (const auto& [isl, run] : runs) piece_of_island[isl] = addRun(*islands, run, f_shift_hz);
  const int tg_island = topo.tgAvailable() ? topo.island(s_.tg.block) : -1;
  if (tg_island >= 0 && !piece_of_island.count(tg_island)) {  // the TG alone: 60 Hz, phase 0
    IslandPiece tg;
    tg.tg = true;
    piece_of_island[tg_island] = islands->add(std::move(tg));
  }
  // Where each live block started, and its terminal's angle against its island's source.
  std::map<int, int> piece_of_block;
  for (size_t b = 0; b < s_.blocks.size(); ++b) {
    const int isl = topo.island(static_cast<int>(b));
    if (isl >= 0 && piece_of_island.count(isl)) piece_of_block[static_cast<int>(b)] = piece_of_island[isl];
  }
  auto runOfBlock = [&](int block) -> const IslandRun* {
    const auto it = runs.find(topo.island(block));
    return it == runs.end() ? nullptr : &it->second;
  };
  std::map<std::pair<int, std::string>, double> offset;
  for (const auto& name : names) {
    const int i = topo.switchIndex(name);
    if (i < 0) continue;
    const auto& w = s_.switches[static_cast<size_t>(i)];
    for (const auto& [block, bus] : {std::pair{w.block_a, w.from_bus}, std::pair{w.block_b, w.to_bus}})
      if (topo.blockEnergized(block)) offset[{block, bus}] = terminalOffsetDeg(bus, runOfBlock(block));
  }

  interlocks::SyncLimits lim;
  lim.frequency_hz = s_.synchronism.frequency_hz;
  lim.voltage_pct = s_.synchronism.voltage_pct;
  lim.angle_deg = s_.synchronism.angle_deg;
  const double assist_hz = std::min(opt_.assist_slip_hz, 0.5 * lim.frequency_hz);
  for (const auto& name : names) {
    SyncOutcome so;
    so.switch_name = name;
    const int i = topo.switchIndex(name);
    if (i < 0 || !topo.joinsTwoIslands(i) || !piece_of_block.count(s_.switches[static_cast<size_t>(i)].block_a) ||
        !piece_of_block.count(s_.switches[static_cast<size_t>(i)].block_b)) {
      const auto r = topo.closeSwitches({name}, [&](int k) { return syncCheck(k, topo); });
      so.closed = r.empty();
      so.reason = r.empty() ? "closed at the interval start (not a tie of two live islands)" : r.front().reason;
      outcomes.push_back(so);
      continue;
    }
    const auto& w = s_.switches[static_cast<size_t>(i)];
    const int pa = islands->openPieceOf(piece_of_block[w.block_a]);
    const int pb = islands->openPieceOf(piece_of_block[w.block_b]);
    if (pa == pb) {  // tied already within this interval: closing a loop
      const auto r = topo.closeSwitches({name}, [&](int k) { return syncCheck(k, topo); });
      so.closed = r.empty();
      so.reason = r.empty() ? "closed a loop of an island tied within this interval" : r.front().reason;
      outcomes.push_back(so);
      continue;
    }
    auto sideState = [&](int block, const std::string& bus) {
      interlocks::SideState st;
      st.name = s_.blocks[static_cast<size_t>(block)].name;
      st.energized = true;
      st.v_pu = side(block, bus, topo).v_pu;
      return st;
    };
    const auto a = sideState(w.block_a, w.from_bus);
    const auto b = sideState(w.block_b, w.to_bus);
    // Both sides sampled at the same instants, from the later start of the two pieces.
    auto sides = [&](double bias_a, double bias_b) {
      const auto ta = islands->trajectory(pa, kSyncSampleS, bias_a);
      const auto tb = islands->trajectory(pb, kSyncSampleS, bias_b);
      const size_t skip_a = ta.t_s.size() > tb.t_s.size() ? ta.t_s.size() - tb.t_s.size() : 0;
      const size_t skip_b = tb.t_s.size() > ta.t_s.size() ? tb.t_s.size() - ta.t_s.size() : 0;
      std::pair<interlocks::SideTrajectory, interlocks::SideTrajectory> out;
      for (size_t k = 0; k + skip_a < ta.t_s.size(); ++k) {
        out.first.t_s.push_back(ta.t_s[k + skip_a]);
        out.first.f_hz.push_back(ta.f_hz[k + skip_a]);
        out.first.angle_deg.push_back(ta.phase_deg[k + skip_a] + offset[{w.block_a, w.from_bus}]);
        out.second.t_s.push_back(tb.t_s[k + skip_b]);
        out.second.f_hz.push_back(tb.f_hz[k + skip_b]);
        out.second.angle_deg.push_back(tb.phase_deg[k + skip_b] + offset[{w.block_b, w.to_bus}]);
      }
      return out;
    };
    auto [ta, tb] = sides(0.0, 0.0);
    auto d = interlocks::checkSswCloseOver(name, a, b, ta, tb, lim);
    double bias_a = 0, bias_b = 0;
    const double settled_slip = ta.f_hz.back() - tb.f_hz.back();
    if (d.code == interlocks::InterlockCode::kSswAngleNotReached && assist_hz > 0 && std::abs(settled_slip) < assist_hz) {
      // The auto-synchronizer's speed bias on the incoming island, towards the nearer
      // edge of the angle window as seen once the islands have settled.
      const auto& A = islands->piece(pa);
      const auto& B = islands->piece(pb);
      auto mass = [](const IslandPiece& p) {
        double m = 0;
        for (const auto& u : p.units) m += u.params.inertia_h_s * u.params.s_rated_kva;
        return m;
      };
      const bool a_incoming = B.tg || B.units.empty() ? true : (A.tg || A.units.empty() ? false : mass(A) <= mass(B));
      const double theta = wrapDeg(ta.angle_deg.back() - tb.angle_deg.back());
      const double limit = lim.angle_deg;
      const double up = theta < -limit ? -limit - theta : 360.0 - limit - theta;
      const double down = theta > limit ? theta - limit : theta + 360.0 - limit;
      const double target = up <= down ? assist_hz : -assist_hz;  // slip a - b wanted
      (a_incoming ? bias_a : bias_b) = a_incoming ? target - settled_slip : settled_slip - target;
      std::tie(ta, tb) = sides(bias_a, bias_b);
      d = interlocks::checkSswCloseOver(name, a, b, ta, tb, lim);
      if (d.accepted()) {
        so.bias_hz = bias_a != 0 ? bias_a : bias_b;
        d.reason += " (" + (bias_a != 0 ? a.name : b.name) + " speed-biased by " + std::to_string(so.bias_hz) + " Hz)";
      }
    }
    so.reason = d.reason;
    if (d.accepted()) {
      const auto r = topo.closeSwitches({name}, [](int) { return std::string{}; });  // the synchronizer decided
      so.closed = r.empty();
      if (!r.empty()) so.reason = r.front().reason;
    }
    if (so.closed) {
      so.t_close_s = d.close_at_s;
      so.angle_deg = d.angle_at_close_deg;
      size_t k = 0;
      while (k + 1 < ta.t_s.size() && ta.t_s[k] < d.close_at_s - 1e-9) ++k;
      so.slip_hz = ta.f_hz[k] - tb.f_hz[k];
      if (bias_b != 0) islands->merge(pb, pa, d.close_at_s, bias_b);
      else islands->merge(pa, pb, d.close_at_s, bias_a);
    }
    outcomes.push_back(so);
  }
  pending_ = std::move(islands);
  return outcomes;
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

double FeederPhysics::shiftOf(const std::vector<double>& f_shift_hz, int g) const {
  return g < static_cast<int>(f_shift_hz.size()) && std::isfinite(f_shift_hz[g]) ? f_shift_hz[g] : 0.0;
}

std::map<int, FeederPhysics::IslandRun> FeederPhysics::startIslands(
    const Topology& topo, const std::map<int, std::pair<double, double>>& meter,
    const std::vector<double>& pv_available_kw, const std::vector<double>& f_shift_hz, StepPhysics& out) {
  const auto& feeder = net_.feeder();
  const int n_gfm = static_cast<int>(s_.gfms.size());
  const bool tg_connected = topo.tgConnected();
  const int tg_island = topo.tgAvailable() ? topo.island(s_.tg.block) : -1;

  // Islands holding GFMs, their GFMs grouped by last interval's island.
  std::map<int, IslandRun> runs;
  for (int g = 0; g < n_gfm; ++g)
    if (topo.islandOfGfm(g) >= 0) runs[topo.islandOfGfm(g)].members.push_back(g);  // a tripped GFM is out
  for (auto& [isl, run] : runs) {
    run.island = isl;
    run.tg = tg_connected && isl == tg_island;
    std::map<int, IslandRun::Group> groups;
    for (int g : run.members) {
      auto& grp = groups[gfm_[g].group];
      grp.gfms.push_back(g);
      grp.state.f_hz = gfm_[g].f_hz;
      grp.state.p_m_kw.push_back(gfm_[g].p_m_kw);
      grp.phase_deg = gfm_[g].phase_deg;
    }
    double m_acc = 0;
    for (auto& [key, grp] : groups) {
      double m = 0;
      for (int g : grp.gfms) m += inertiaKws(s_.gfms[g]);
      run.phase_deg = run.groups.empty() ? grp.phase_deg
                                         : wrapDeg(run.phase_deg + wrapDeg(grp.phase_deg - run.phase_deg) * m / (m_acc + m));
      m_acc += m;
      run.groups.push_back(std::move(grp));
    }
    if (run.tg) run.phase_deg = 0;
    for (int g : run.members)
      if (run.slack < 0 || s_.gfms[g].s_rated_kva > s_.gfms[run.slack].s_rated_kva) run.slack = g;
  }
  auto unitsOf = [&](const IslandRun& run) {
    std::vector<GfmUnit> u;
    for (int g : run.members) u.push_back(unitOf(s_.gfms[g], shiftOf(f_shift_hz, g)));
    return u;
  };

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
  // The injecting GFMs' first-solution power: their QSS share, or beside the TG their last output.
  auto injectedKw = [&](const IslandRun& run) {
    std::vector<double> share;
    if (!run.tg) dynamics::mergedQssFrequencyHz(unitsOf(run), run.load_est_kw, &share);
    std::vector<double> p(run.members.size());
    for (size_t j = 0; j < run.members.size(); ++j) p[j] = run.tg ? gfm_[run.members[j]].p_end_kw : share[j];
    return p;
  };
  for (auto& [isl, run] : runs) {
    const auto p = injectedKw(run);
    for (size_t j = 0; j < run.members.size(); ++j) {
      const int g = run.members[j];
      if (g == run.slack && !run.tg) continue;
      setGfmInjection(g, p[j], 0.0);
    }
  }
  const auto first = solvePowerFlow();
  for (auto& [isl, run] : runs) {
    run.demand_kw = run.load_est_kw;
    if (!first.converged()) continue;
    // The island's total source power: the slack (or the TG) plus the injecting GFMs.
    const auto slack_kva = sourceKva(first, run.tg ? kTgSource : s_.gfms[run.slack].name);
    double p = slack_kva.real();
    const auto inj = injectedKw(run);
    for (size_t j = 0; j < run.members.size(); ++j)
      if (run.members[j] != run.slack || run.tg) p += inj[j];
    run.demand_kw = p;
    run.q_total_kvar = slack_kva.imag();
  }
  return runs;
}

int FeederPhysics::addRun(IntervalIslands& islands, const IslandRun& run, const std::vector<double>& f_shift_hz) const {
  int open = -1;
  for (const auto& grp : run.groups) {
    IslandPiece p;
    p.gfms = grp.gfms;
    for (int g : grp.gfms) p.units.push_back(unitOf(s_.gfms[g], shiftOf(f_shift_hz, g)));
    p.start = grp.state;
    p.tg = run.tg;
    p.phase_start_deg = grp.phase_deg;
    p.demand_kw = open < 0 ? run.demand_kw : 0.0;  // the merged piece sums them
    const int id = islands.add(std::move(p));
    open = open < 0 ? id : islands.merge(open, id, 0.0);
  }
  return open;
}

const StepPhysics& FeederPhysics::advance(const Topology& topo,
                                          const std::map<int, std::pair<double, double>>& meter,
                                          const std::vector<double>& pv_available_kw,
                                          const std::vector<double>& f_shift_hz, int dt_s) {
  StepPhysics out;
  const auto& feeder = net_.feeder();
  const int tg_island = topo.tgAvailable() ? topo.island(s_.tg.block) : -1;
  auto runs = startIslands(topo, meter, pv_available_kw, f_shift_hz, out);

  // The dynamics of each island over the interval: the synchronizer's pieces when it
  // closed ties in this interval, else each island from t = 0.
  IslandSimOptions sim_options;
  sim_options.dt_s = opt_.sim_dt_s;
  std::unique_ptr<IntervalIslands> islands = std::move(pending_);
  if (!islands || islands->durationS() != dt_s) islands = std::make_unique<IntervalIslands>(dt_s, sim_options);
  for (auto& [isl, run] : runs) {
    std::set<int> open;
    for (const auto& grp : run.groups) {
      int p = islands->openPieceOfGfm(grp.gfms.front());
      if (p < 0) {
        IslandRun alone = run;
        alone.groups = {grp};
        p = addRun(*islands, alone, f_shift_hz);
      }
      open.insert(p);
    }
    int piece = *open.begin();
    for (auto it = std::next(open.begin()); it != open.end(); ++it)  // tied without the synchronizer
      piece = islands->merge(piece, *it, std::max(islands->piece(piece).t_start_s, islands->piece(*it).t_start_s));
    islands->finish(piece, run.demand_kw, run.tg);
  }
  for (auto& note : islands->notes()) out.notes.push_back(std::move(note));
  std::map<int, GfmInterval> gi;
  for (auto& [isl, run] : runs)
    for (int g : run.members) gi[g] = islands->gfmInterval(g);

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
    for (int g : run.members) {
      if (run.tg) {
        setGfmInjection(g, gi[g].p_end_kw, 0.0);
      } else if (g != run.slack) {
        const double q = run.q_total_kvar * s_.gfms[g].s_rated_kva / s_total;
        setGfmInjection(g, gi[g].p_end_kw, q);
        const auto& phases = feeder.bus(s_.gfms[g].bus).phases;
        for (int ph : phases)
          follower_kva[{g, ph}] = powerflow::Complex(gi[g].p_end_kw, q) / static_cast<double>(phases.size());
        // Droops scale with ratings, so the VSG dynamics split P by rating too.
        const double share = s_.gfms[g].s_rated_kva / s_total;
        followers.push_back({g, share, s_.gfms[run.slack].name});
      }
    }
  }
  auto pf = solvePowerFlow();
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
    pf = solvePowerFlow();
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
    double s_total = 0;
    for (int g : run.members) s_total += s_.gfms[g].s_rated_kva;
    const double island_loss_kw = pf.converged() && !run.tg ? islandLossKw(pf, s_.gfms[run.slack].name) : 0.0;
    std::vector<GfmUnit> units;
    for (int g : run.members) units.push_back(unitOf(s_.gfms[g], shiftOf(f_shift_hz, g)));
    for (int g : run.members) {
      const auto& spec = s_.gfms[g];
      const auto unit = unitOf(spec, shiftOf(f_shift_hz, g));
      const auto& sim = gi[g];
      auto& r = out.gfms[g];
      auto& c = gfm_[g];
      r.name = spec.name;
      r.island = isl;
      r.tg_tied = run.tg;
      r.f_shift_hz = unit.f_shift_hz;
      r.f_start_hz = run.tg && sim.pieces == 1 ? kNomHz : sim.f_start_hz;
      r.f_hz = sim.f_end_hz;
      r.f_min_hz = sim.f_min_hz;
      r.f_max_hz = sim.f_max_hz;
      r.delivered_kwh = sim.energy_kwh;
      c.energy_kwh -= sim.energy_kwh;
      r.energy_kwh = c.energy_kwh;
      r.soc = spec.e_max_kwh > 0 ? c.energy_kwh / spec.e_max_kwh : 0.0;
      r.dp_kw = sim.p_end_kw - c.p_end_kw;
      r.shift_step_hz = r.f_shift_hz - c.f_shift_hz;
      r.sim_nadir_hz = r.dp_kw >= 0 ? sim.f_min_hz : sim.f_max_hz;
      r.sim_rocof_hz_s = sim.rocof_hz_s;
      r.sim_rocof_window_hz_s = sim.rocof_window_hz_s;
      r.sim_qss_hz = sim.f_end_hz;
      if (run.tg) {
        r.pred_nadir_hz = r.pred_qss_hz = kNomHz;
        r.pred_rocof_hz_s = 0;
      } else {
        // The MPC's closed form for the load step and the shift together (VsgResponse.h).
        const dynamics::VsgResponse predicted(unit.params, r.dp_kw, r.shift_step_hz);
        r.pred_rocof_hz_s = predicted.peakRateHzPerS();
        const double lo = predicted.lowestHz(), hi = predicted.highestHz();
        r.pred_nadir_hz = r.f_start_hz + (std::abs(lo) >= std::abs(hi) ? lo : hi);
        r.pred_qss_hz = dynamics::mergedQssFrequencyHz(units, run.demand_kw);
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
        r.p_kw = sim.p_end_kw;
        r.q_kvar = 0.0;
        p_ph.fill(r.p_kw / 3.0);
        q_ph.fill(0.0);
      }
      r.p_phase_kw = p_ph;
      r.q_phase_kvar = q_ph;
      r.loss_kw = island_loss_kw * spec.s_rated_kva / s_total;
      const auto rating = interlocks::checkGfmRating(spec.name, p_ph, q_ph, spec.s_rated_kva);
      r.over_rating = !rating.accepted();
      if (r.over_rating) r.rating_reason = rating.reason;
      // Limit checks.
      auto& v = out.violations;
      if (r.over_rating) ++v.gfm_rating;
      if (!run.tg || sim.pieces > 1) {
        if (r.f_min_hz < lim.frequency_min_hz - kEps || r.f_max_hz > lim.frequency_max_hz + kEps) ++v.frequency;
        if (std::abs(r.sim_rocof_hz_s) > lim.rocof_hz_per_s + kEps) ++v.rocof;
        if (std::abs(r.sim_qss_hz - kNomHz) > lim.qss_max_deviation_hz + kEps) ++v.qss;
        if (std::abs(r.sim_nadir_hz - r.f_start_hz) > lim.nadir_max_deviation_hz + kEps) ++v.nadir;
      }
      if (r.soc < spec.soc_min - kEps || r.soc > 1.0 + kEps) ++v.soc;
      // Carried to the next interval.
      c.f_hz = sim.f_end_hz;
      c.p_m_kw = sim.p_m_end_kw;
      c.p_end_kw = sim.p_end_kw;
      c.f_shift_hz = r.f_shift_hz;
      c.phase_deg = sim.phase_end_deg;
      c.group = group;
      c.tg_tied = run.tg;
    }
  }
  if (!pf.converged()) {
    // The TG's output from the dynamics when the network solution failed.
    out.tg_p_kw = islands->tgEndKw();
  }
  last_ = std::move(out);
  return last_;
}

void FeederPhysics::setState(State st) {
  if (st.gfms.size() != gfm_.size())
    throw std::invalid_argument("physics state: " + std::to_string(st.gfms.size()) + " GFMs, the scenario has " +
                                std::to_string(gfm_.size()));
  gfm_ = std::move(st.gfms);
  last_v_ = std::move(st.last_v);
  last_ = std::move(st.last);
  ac_failures_ = st.ac_failures;
  pending_.reset();
}

}  // namespace gei::physics
