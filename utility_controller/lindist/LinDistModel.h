#pragma once
// LinDist3Flow (the paper's ref. cheng2022; Gan & Low's linearized unbalanced
// branch flow): squared voltage magnitudes v, lossless per-phase branch flows
// P, Q, and per-branch phase-coupling matrices built from the 3x3 series
// impedance Z with the balanced-angle assumption (alpha = e^{-j 2 pi / 3}):
//
//   Rbar[p][q] = Re(Z[p][q] * alpha^(q - p)),  Xbar[p][q] = Im(Z[p][q] * alpha^(q - p))
//   v_j = v_i - 2 (Rbar P_ij + Xbar Q_ij)      (line i -> j)
//   v_j = a^2 v_i                               (regulator / transformer, per phase)
//   P_ij = sum_{l: j -> l} P_jl + p_j           (nodal balance, lossless)
//
// Plain data for the MILP; a direct solve for a fixed topology lives in
// LinDistSolve.h.
#include <array>
#include <string>
#include <vector>

#include "common/feeder/FeederModel.h"

namespace gei::lindist {

using Matrix3 = std::array<std::array<double, 3>, 3>;  // [phase - 1][phase - 1]

enum class BranchKind { Line, Transformer };

struct Branch {
  std::string name;          // line name, or the regulator bank / transformer name
  int from_bus = -1, to_bus = -1;
  std::vector<int> phases;   // phases carried (1..3), sorted
  BranchKind kind = BranchKind::Line;
  bool is_switch = false;
  bool enabled = true;       // false for a normally open tie (disabled line)
  // Lines: the coupling matrices (zero rows/columns for absent phases).
  // *_ohm in ohm; *_pu with v in pu^2 of the from-bus line-to-neutral base and
  // P, Q in pu of LinDistModel::s_base_kva per phase.
  Matrix3 rbar_ohm{}, xbar_ohm{}, rbar_pu{}, xbar_pu{};
  // Transformers: v_to = ratio^2 v_from per phase (pu ratio incl. taps); 1 for lines.
  std::array<double, 3> ratio{1.0, 1.0, 1.0};
  double norm_amps = 0.0;    // 0 = no rating in the data
  double rating_kva_per_phase = 0.0;  // norm_amps * V_ln base, 0 = none
};

// A constant power at a bus phase, positive = consumption (kW, kvar).
struct NodalPower {
  int bus = -1;
  int phase = 1;
  double p_kw = 0.0, q_kvar = 0.0;
};

// incidence: branch b leaves bus `from` (sign +1) and enters `to` (sign -1).
struct Incidence {
  int bus, branch, sign;
};

struct LinDistModel {
  double s_base_kva = 1000.0;  // per-phase power base of the *_pu values
  std::vector<std::string> bus_names;
  std::vector<std::vector<int>> bus_phases;
  std::vector<double> bus_kv_ll;  // voltage base per bus
  std::vector<Branch> branches;
  std::vector<Incidence> incidence;
  // The feeder's own loads at nominal voltage, per phase (delta loads split to
  // phases with the balanced-angle assumption), and capacitors as negative q
  // at nominal voltage.
  std::vector<NodalPower> nominal_loads;
  std::vector<NodalPower> capacitors;

  int busIndex(const std::string& name) const;      // -1 if absent
  int branchIndex(const std::string& name) const;   // -1 if absent
};

// Builds the model from the feeder (current taps and enabled flags).
LinDistModel buildLinDistModel(const feeder::FeederModel& feeder, double s_base_kva = 1000.0);

// Balanced-angle coupling of a phase pair: the (p, q) entry of Rbar + j Xbar.
feeder::Complex couple(feeder::Complex z_pq, int p, int q);

}  // namespace gei::lindist
