#include "grid_sim/physics/IntervalIslands.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/dynamics/VsgAlgebra.h"
#include "grid_sim/interlocks/SwitchInterlock.h"

namespace gei::physics {

using dynamics::IslandSimResult;

namespace {

constexpr double kZeroLengthS = 1e-9;

double wrapDeg(double a) { return interlocks::wrapAngleDeg(a); }

double inertia(const std::vector<dynamics::GfmUnit>& units) {
  double m = 0;
  for (const auto& u : units) m += u.params.inertia_h_s * u.params.s_rated_kva;
  return m;
}

double largerMagnitude(double a, double b) { return std::abs(b) > std::abs(a) ? b : a; }

// A run of no length (a tie closed at the piece's start, or a TG without GFMs): the
// state as it is.
IslandSimResult standStill(const IslandPiece& p, double f_nom) {
  IslandSimResult r;
  const double f = p.tg ? f_nom : p.start.f_hz;
  r.f_start_hz = p.start.f_hz;
  r.f_min_hz = r.f_max_hz = r.f_end_hz = f;
  r.final_state = p.start;
  r.final_state.f_hz = f;
  for (size_t j = 0; j < p.units.size(); ++j) {
    dynamics::GfmSummary g;
    g.name = p.units[j].name;
    g.p_start_kw = g.p_end_kw = g.p_min_kw = g.p_max_kw = j < p.start.p_m_kw.size() ? p.start.p_m_kw[j] : 0.0;
    r.gfms.push_back(g);
  }
  return r;
}

}  // namespace

IntervalIslands::IntervalIslands(double duration_s, dynamics::IslandSimOptions options)
    : duration_s_(duration_s), options_(options) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s))
    throw std::invalid_argument("IntervalIslands: the interval must be positive");
}

int IntervalIslands::add(IslandPiece piece) {
  piece.t_start_s = 0.0;
  piece.done = false;
  if (piece.tg) piece.phase_start_deg = 0.0;
  pieces_.push_back(std::move(piece));
  merged_into_.push_back(-1);
  return size() - 1;
}

int IntervalIslands::openPieceOf(int i) const {
  while (i >= 0 && merged_into_.at(static_cast<size_t>(i)) >= 0) i = merged_into_[static_cast<size_t>(i)];
  return i;
}

int IntervalIslands::openPieceOfGfm(int g) const {
  for (int i = 0; i < size(); ++i)
    if (merged_into_[static_cast<size_t>(i)] < 0 && !pieces_[static_cast<size_t>(i)].done) {
      const auto& v = pieces_[static_cast<size_t>(i)].gfms;
      if (std::find(v.begin(), v.end(), g) != v.end()) return i;
    }
  return -1;
}

IslandSimResult IntervalIslands::runPiece(IslandPiece& p, double t_end_s, double trace_every_s) const {
  const double length = t_end_s - p.t_start_s;
  if (p.units.empty() || length < kZeroLengthS) return standStill(p, options_.f_nom_hz);
  auto units = p.units;
  for (auto& u : units) u.f_shift_hz += p.bias_hz;
  auto o = options_;
  o.duration_s = length;
  o.tg_connected = p.tg;
  o.trace_every_s = trace_every_s;
  IslandSimResult r;
  try {
    r = dynamics::simulateIsland(units, p.start, {{0.0, p.demand_kw}}, o);
  } catch (const std::exception& e) {
    r.status = dynamics::SimStatus::kDiverged;
    r.message = std::string("refused: ") + e.what();
  }
  if (r.status == dynamics::SimStatus::kOk) return r;
  // The algebraic steady state instead, said in notes().
  p.diverged = true;
  const std::string why = r.message;
  const auto ss = dynamics::steadyState(units, p.demand_kw, o);
  std::vector<double> share;
  if (!p.tg) dynamics::mergedQssFrequencyHz(units, p.demand_kw, &share);
  r = {};
  r.message = why;
  r.f_start_hz = p.start.f_hz;
  r.f_min_hz = std::min(p.start.f_hz, ss.f_hz);
  r.f_max_hz = std::max(p.start.f_hz, ss.f_hz);
  r.f_end_hz = ss.f_hz;
  r.final_state = ss;
  r.phase_advance_deg = 360.0 * (ss.f_hz - options_.f_nom_hz) * length;
  for (size_t j = 0; j < units.size(); ++j) {
    dynamics::GfmSummary gs;
    gs.name = units[j].name;
    gs.p_end_kw = p.tg ? ss.p_m_kw[j] : share[j];
    gs.energy_kwh = gs.p_end_kw * length / 3600.0;
    r.gfms.push_back(gs);
  }
  return r;
}

PieceTrajectory IntervalIslands::trajectory(int i, double sample_s, double extra_bias_hz) const {
  IslandPiece p = pieces_.at(static_cast<size_t>(i));
  if (merged_into_[static_cast<size_t>(i)] >= 0 || p.done)
    throw std::logic_error("IntervalIslands::trajectory: piece " + std::to_string(i) + " is not open");
  p.bias_hz += extra_bias_hz;
  PieceTrajectory out;
  const auto n = static_cast<long>(std::floor((duration_s_ - p.t_start_s) / sample_s + 1e-9));
  if (p.units.empty() || p.tg) {  // at f_nom, phase 0 (a TG-tied island follows the TG)
    for (long k = 0; k <= n; ++k) {
      out.t_s.push_back(p.t_start_s + static_cast<double>(k) * sample_s);
      out.f_hz.push_back(options_.f_nom_hz);
      out.phase_deg.push_back(0.0);
    }
    return out;
  }
  const auto r = runPiece(p, duration_s_, sample_s);
  if (r.trace.empty()) {  // diverged: the steady state as a straight line
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * sample_s;
      out.t_s.push_back(p.t_start_s + t);
      out.f_hz.push_back(r.f_end_hz);
      out.phase_deg.push_back(p.phase_start_deg + 360.0 * (r.f_end_hz - options_.f_nom_hz) * t);
    }
    return out;
  }
  for (const auto& pt : r.trace) {
    out.t_s.push_back(p.t_start_s + pt.t_s);
    out.f_hz.push_back(pt.f_hz);
    out.phase_deg.push_back(p.phase_start_deg + pt.phase_deg);
  }
  return out;
}

int IntervalIslands::merge(int a, int b, double t_s, double bias_a_hz) {
  if (a == b || openPieceOf(a) != a || openPieceOf(b) != b || pieces_.at(static_cast<size_t>(a)).done ||
      pieces_.at(static_cast<size_t>(b)).done)
    throw std::logic_error("IntervalIslands::merge: pieces must be two different open pieces");
  auto& pa = pieces_[static_cast<size_t>(a)];
  auto& pb = pieces_[static_cast<size_t>(b)];
  if (t_s < std::max(pa.t_start_s, pb.t_start_s) - kZeroLengthS || t_s > duration_s_ + kZeroLengthS)
    throw std::logic_error("IntervalIslands::merge: the close instant is outside both pieces' runs");
  pa.bias_hz += bias_a_hz;
  for (IslandPiece* p : {&pa, &pb}) {
    p->run = runPiece(*p, t_s, 0.0);
    p->t_end_s = t_s;
    p->done = true;
  }
  IslandPiece m;
  m.gfms = pa.gfms;
  m.gfms.insert(m.gfms.end(), pb.gfms.begin(), pb.gfms.end());
  m.units = pa.units;
  m.units.insert(m.units.end(), pb.units.begin(), pb.units.end());
  m.tg = pa.tg || pb.tg;
  m.demand_kw = pa.demand_kw + pb.demand_kw;
  m.t_start_s = t_s;
  const auto& ea = pa.run.final_state;
  const auto& eb = pb.run.final_state;
  if (pa.units.empty()) m.start = eb;
  else if (pb.units.empty()) m.start = ea;
  else m.start = dynamics::mergeStates(pa.units, ea, pb.units, eb);
  if (m.tg) m.start.f_hz = options_.f_nom_hz;
  const double ma = inertia(pa.units), mb = inertia(pb.units);
  const double phase_a = wrapDeg(pa.phase_start_deg + pa.run.phase_advance_deg);
  const double phase_b = wrapDeg(pb.phase_start_deg + pb.run.phase_advance_deg);
  m.phase_start_deg = m.tg || ma + mb <= 0 ? 0.0 : wrapDeg(phase_a + wrapDeg(phase_b - phase_a) * mb / (ma + mb));
  pieces_.push_back(std::move(m));
  merged_into_.push_back(-1);
  const int id = size() - 1;
  merged_into_[static_cast<size_t>(a)] = merged_into_[static_cast<size_t>(b)] = id;
  return id;
}

void IntervalIslands::finish(int i, double demand_kw, bool tg) {
  auto& p = pieces_.at(static_cast<size_t>(i));
  if (merged_into_[static_cast<size_t>(i)] >= 0 || p.done)
    throw std::logic_error("IntervalIslands::finish: piece " + std::to_string(i) + " is not open");
  p.demand_kw = demand_kw;
  if (tg && !p.tg) {
    p.tg = true;
    p.phase_start_deg = 0.0;
  }
  p.run = runPiece(p, duration_s_, 0.0);
  p.t_end_s = duration_s_;
  p.done = true;
}

GfmInterval IntervalIslands::gfmInterval(int g) const {
  GfmInterval out;
  for (const auto& p : pieces_) {
    const auto it = std::find(p.gfms.begin(), p.gfms.end(), g);
    if (it == p.gfms.end()) continue;
    if (!p.done) throw std::logic_error("IntervalIslands::gfmInterval: a piece of GFM " + std::to_string(g) + " has not run");
    const auto j = static_cast<size_t>(it - p.gfms.begin());
    const auto& r = p.run;
    // A piece tied at its own start (merged at t = 0) never ran: the GFM starts in the next.
    if (p.t_end_s - p.t_start_s < kZeroLengthS && merged_into_[static_cast<size_t>(&p - pieces_.data())] >= 0) continue;
    if (out.pieces == 0) {
      out.f_start_hz = r.f_start_hz;
      out.f_min_hz = r.f_min_hz;
      out.f_max_hz = r.f_max_hz;
    }
    out.f_min_hz = std::min(out.f_min_hz, r.f_min_hz);
    out.f_max_hz = std::max(out.f_max_hz, r.f_max_hz);
    out.f_end_hz = r.f_end_hz;
    out.rocof_hz_s = largerMagnitude(out.rocof_hz_s, r.rocof_max_hz_s);
    out.rocof_window_hz_s = largerMagnitude(out.rocof_window_hz_s, r.rocof_window_hz_s);
    if (j < r.gfms.size()) {
      out.energy_kwh += r.gfms[j].energy_kwh;
      out.p_end_kw = r.gfms[j].p_end_kw;
    }
    out.p_m_end_kw = j < r.final_state.p_m_kw.size() ? r.final_state.p_m_kw[j] : out.p_end_kw;
    out.phase_end_deg = p.tg ? 0.0 : wrapDeg(p.phase_start_deg + r.phase_advance_deg);
    ++out.pieces;
  }
  return out;
}

double IntervalIslands::tgEndKw() const {
  double kw = 0;
  for (size_t i = 0; i < pieces_.size(); ++i)
    if (merged_into_[i] < 0 && pieces_[i].done && pieces_[i].tg && !pieces_[i].units.empty())
      kw += pieces_[i].run.tg_p_end_kw;
  return kw;
}

std::vector<std::string> IntervalIslands::notes() const {
  std::vector<std::string> out;
  for (const auto& p : pieces_)
    if (p.diverged) out.push_back("island dynamics (GFMs from index " + std::to_string(p.gfms.empty() ? -1 : p.gfms.front()) +
                                  ", from t = " + std::to_string(p.t_start_s) + " s): " + p.run.message +
                                  "; the algebraic steady state is used");
  return out;
}

}  // namespace gei::physics
