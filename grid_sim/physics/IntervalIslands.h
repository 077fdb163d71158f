#pragma once
// The islands of one interval when synchronizing switches close inside it. Every island
// runs on its own (a "piece") from the interval start; when the synchronizer closes a
// tie at t, the two pieces' runs end at t and one piece, started from their merged
// state (dynamics::mergeStates), runs from t on. Each piece's net demand is constant
// over its run (the interval's load step takes effect at t = 0). A piece tied to the
// TG runs at f_nom with phase 0; a TG-only piece has no GFMs and no dynamics.
#include <string>
#include <vector>

#include "common/dynamics/IslandSimulator.h"

namespace gei::physics {

struct IslandPiece {
  std::vector<int> gfms;                 // GFM indices
  std::vector<dynamics::GfmUnit> units;  // same order
  dynamics::IslandState start;           // at t_start_s
  double demand_kw = 0.0;                // net demand its GFMs (or the TG) supply
  bool tg = false;
  double phase_start_deg = 0.0;          // its voltage-forming phase at t_start_s
  double bias_hz = 0.0;                  // synchronizer speed bias on all its GFMs' references
  // Set by the run.
  double t_start_s = 0.0, t_end_s = 0.0;
  dynamics::IslandSimResult run;         // over [t_start_s, t_end_s]
  bool done = false;                     // run made; merged or finished
  bool diverged = false;                 // run replaced by the algebraic steady state
};

// A piece's frequency and phase sampled from its start to the interval's end, as if no
// other tie closed.
struct PieceTrajectory {
  std::vector<double> t_s, f_hz, phase_deg;
};

// One GFM's interval across the pieces it ran in.
struct GfmInterval {
  double f_start_hz = 60, f_min_hz = 60, f_max_hz = 60, f_end_hz = 60;
  double rocof_hz_s = 0, rocof_window_hz_s = 0;
  double energy_kwh = 0, p_end_kw = 0, p_m_end_kw = 0;
  double phase_end_deg = 0;
  int pieces = 0;  // how many it ran in (2+: it synchronized within the interval)
};

class IntervalIslands {
 public:
  IntervalIslands(double duration_s, dynamics::IslandSimOptions options);

  // An island at the interval start; returns its piece index.
  int add(IslandPiece piece);
  // The open (not yet merged) piece a piece became, following merges.
  int openPieceOf(int piece) const;
  // The open piece holding GFM g, -1 when none does.
  int openPieceOfGfm(int g) const;
  const IslandPiece& piece(int i) const { return pieces_.at(static_cast<size_t>(i)); }
  int size() const { return static_cast<int>(pieces_.size()); }
  double durationS() const { return duration_s_; }

  // Open piece i run to the interval end (its bias plus extra_bias_hz), sampled every
  // sample_s from its start. Does not change the piece.
  PieceTrajectory trajectory(int i, double sample_s, double extra_bias_hz = 0.0) const;
  // Open pieces a and b run to t_s (a with bias_a_hz), then as one: returns the new piece.
  int merge(int a, int b, double t_s, double bias_a_hz = 0.0);
  // Open piece i runs to the interval end with this demand (the island's, after all
  // closes) and this TG tie.
  void finish(int i, double demand_kw, bool tg);

  // Every piece GFM g ran in, in time order, combined. Requires its last piece finished.
  GfmInterval gfmInterval(int g) const;
  // The TG's output at the end (0 when no finished piece is TG-tied with GFMs).
  double tgEndKw() const;
  // Notes on pieces whose dynamics diverged (their run is the algebraic steady state).
  std::vector<std::string> notes() const;

 private:
  dynamics::IslandSimResult runPiece(IslandPiece& p, double t_end_s, double trace_every_s) const;

  double duration_s_;
  dynamics::IslandSimOptions options_;
  std::vector<IslandPiece> pieces_;
  std::vector<int> merged_into_;
};

}  // namespace gei::physics
