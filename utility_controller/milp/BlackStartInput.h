#pragma once
// Everything the black-start MILP needs for one receding-horizon step, as plain
// data (the "snapshot"). Produced by the controller from GridState, the feeder's
// LinDist3Flow data and the received flexibility ranges.
//
// Conventions
// - Intervals j = 1..N; interval j spans [t0 + (j-1) dt, t0 + j dt). Index 0 of
//   every per-interval vector is interval 1 (applied now). "now" fields are the
//   given state at j = 0.
// - Powers in kW / kvar per phase unless named otherwise; voltages in the model
//   are v = |V|^2 in pu^2.
// - Line matrices are LinDist3Flow's R-bar / X-bar in OHM, converted with the
//   network's base_kv_ll and base_kva (three-phase base):
//   Z_base = kV_LL^2 * 1000 / kVA_base, per-phase S_base = kVA_base / 3, and
//   v_j = v_i - 2 (Rbar P_ij + Xbar Q_ij) per phase row, P and Q in pu.
// - Frequency semantics shared with the VSG dynamics library (GFM powers in pu
//   of its s_rated):  f = f_nom (1 - P/(S (D + k_f))) + shift;
//   RoCoF [Hz/s] = f_nom dP / (2 H S); nadir deviation [Hz] =
//   f_nom dP / (S (D + k_f)) (1 + gamma), dP = step between consecutive intervals.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/core/SimTime.h"

namespace gei::milp {

using PhaseSet = std::array<bool, 3>;  // phases a, b, c present
using Matrix3 = std::array<std::array<double, 3>, 3>;

enum class SwitchKind { Esw, Ssw };

struct Horizon {
  int n = 12;
  std::int64_t dt_s = 900;
  SimSeconds t0_s = 0;
};

struct Bus {
  std::string name;
  PhaseSet phases{};
  int block = -1;
  bool is_gfm_bus = false;
  bool is_tg_bus = false;
};

struct Line {
  std::string name;
  int from = -1;  // bus indices
  int to = -1;
  PhaseSet phases{};
  Matrix3 rbar_ohm{};
  Matrix3 xbar_ohm{};
  double rating_kva = 0.0;  // per-phase thermal rating; also the flow big-M
  int switch_index = -1;    // the switch this line models, or -1
  // Regulators / transformers: v_to = ratio^2 v_from - 2 (Rbar P + Xbar Q), per phase.
  std::array<double, 3> v_ratio{1.0, 1.0, 1.0};
  // Impedance base of this line (ohm); 0 = the network's (base_kv_ll, base_kva).
  double z_base_ohm = 0.0;
};

struct Switch {
  std::string name;
  SwitchKind kind = SwitchKind::Esw;
  int block_a = -1;
  int block_b = -1;
  bool closed_now = false;
};

struct Block {
  std::string name;
  bool energized_now = false;
  int island_now = -1;  // island id now (-1 when de-energized)
};

struct Network {
  double base_kv_ll = 4.16;
  double base_kva = 1000.0;
  std::vector<Bus> buses;
  std::vector<Line> lines;
  std::vector<Switch> switches;
  std::vector<Block> blocks;
};

// Grid-forming BESS with VSG control. D and k_f in pu on s_rated.
struct Gfm {
  std::string name;
  int bus = -1;
  double s_rated_kva = 0.0;
  double e_max_kwh = 0.0;
  double e_now_kwh = 0.0;
  double e_min_kwh = 0.0;  // the floor the battery may not go below (scenario soc_min * e_max)
  double h_s = 5.0;
  double damping_pu = 0.0;
  double droop_pu = 20.0;
  double governor_tau_s = 0.5;  // T_g of the VSG's active-power loop (common/dynamics/VsgParams.h)
  double gamma = 0.0;           // the paper's nadir factor of a load step (reported nadir column)
  double f_nom_hz = 60.0;
  double v_ref_pu = 1.0;
  double rocof_max_hz_per_s = 1.0;
  double nadir_max_dev_hz = 1.0;
  double qss_max_dev_hz = 0.5;
  double syn_min_hz = -0.5;
  double syn_max_hz = 0.5;
  double p_now_kw = 0.0;  // total over phases, present output as a lossless flow counts it (measured less losses)
  double f_now_hz = 60.0;
  // Absolute band for the transient after each step: the previous interval's frequency
  // minus the nadir deviation stays inside it (wide open by default).
  double f_min_hz = 0.0;
  double f_max_hz = 1e6;
  double shift_now_hz = 0.0;  // the frequency reference shift applied now
  // The verifier's cut (PlanVerifier): the first interval's frequency excursions (nadir,
  // band room, RoCoF) are planned within this fraction of what the limits allow.
  double first_step_scale = 1.0;
  // The verifier's cut for an island the stated mismatch alone would take out of the band
  // (a loaded island near its limit): the first interval's band rows hold for the whole
  // mismatch, without the exemption that always lets a zero step through, so the plan must
  // move the frequency away from the band edge (a shift, or less load).
  bool first_band_full_mismatch = false;
  // The stated bound on how far the realized output may be from the planned one in any
  // interval (kW, >= 0): the response and QSS rows hold for every load step within it
  // (the MPC states it from the loads it cannot see exactly, MpcPolicy.cpp).
  double step_mismatch_kw = 0.0;
};

// Grid-following PV: injects only when its block is energized, up to forecast.
struct Pv {
  std::string name;
  int bus = -1;
  PhaseSet phases{};
  std::vector<double> forecast_kw;  // [N], total over phases
};

struct House {
  std::string id;
  int bus = -1;
  PhaseSet phases{};
  bool has_gei = false;
  std::vector<double> lower_kw;     // [N], GEI only: lower <= dispatch <= upper
  std::vector<double> upper_kw;     // [N], GEI only
  std::vector<double> forecast_kw;  // [N], passive houses: fixed load once picked up
  double kvar_per_kw = 0.0;         // q = kvar_per_kw * p
  bool picked_up_now = false;       // passive houses: connected now
};

// Transmission grid behind its synchronizing switch. bus = -1: no TG in the model.
struct Tg {
  int bus = -1;
  double s_rated_kva = 0.0;
  std::vector<bool> available;  // [N]
};

struct Options {
  double time_limit_s = 45.0;
  double rel_gap = 0.005;
  int threads = 2;
  double eps_flow_kw = 0.5;       // SSW_P/SSW_Q: |flow| at the closing instant
  double eps_f_hz = 0.02;         // SSW_F: frequency agreement across a closed SSW
  double shed_penalty = 1000.0;   // weight of a shed kWh against a served kWh (last resort)
  int polygon_sides = 16;         // Power_capacity_limit / TG_power polygons
  double capacity_fraction = 1.0; // of each GFM's rating the plan may use (a margin for model error)
  // Objective weight (kWh) of each interval a load block is energized: among plans that
  // restore about the same energy, the one that reaches customers sooner.
  double block_weight_kwh = 1.0;
  double state_tolerance = 1e-6;  // slack on rows coupling to the given state
  // Two-stage solve: the block-level model (BlockReduction.h) first, its decisions then
  // checked on the full network by an LP; the full MILP only when that check fails.
  bool block_first = true;
  // The network-checked plan is used when the full network costs at most this fraction
  // of its objective against the block-level plan; otherwise the full MILP runs. Its gap
  // is reported against the block-level bound (a valid bound for the full model).
  double accept_gap = 0.05;
  // The full MILP is started only with at least this much of the step's time limit left:
  // CBC's root on the full model (LP, cuts) does not look at the clock and took 10-30 s,
  // so a shorter run overran the step and returned its start. With less time left the
  // best network-checked start is the plan.
  double min_full_milp_s = 15.0;
  // The most a plan found outside CBC spends on its switching bound (switchingBound; 0:
  // none). On IEEE 123 at 100 % GEI it proves 09:45 on in 0.1-3 s; at 09:00-09:30 it
  // proves 1 % in 14-17 s and is at 0.3-0.8 % after 30 s, within the step's 45 s.
  double bound_time_s = 30.0;
  // Interval 1: no ESW closes while an SSW synchronizes two live islands. The model shares
  // a synchronizing interval's steps over the merged island, but the synchronizer closes
  // some seconds in: until then a block an ESW energizes loads its own side alone. The
  // plan check's repair sets it when an island fails alone before its close.
  bool sync_before_pickup_first = false;
  // Interval 1: no SSW synchronizes two live islands (they stay apart, each planned as
  // itself); the repair's next step when an island still fails alone before its close.
  bool no_sync_first = false;
};

struct BlackStartInput {
  Horizon horizon;
  Network network;
  std::vector<Gfm> gfms;
  std::vector<Pv> pvs;
  std::vector<House> houses;
  Tg tg;
  Options options;
};

// Problems with the input (empty when it is consistent), each naming the field.
std::vector<std::string> validate(const BlackStartInput& in);

// Index of the block holding the TG bus, or -1.
int tgBlock(const BlackStartInput& in);
// Blocks that hold a GFM bus (they can be energized without a switch).
std::vector<bool> sourceBlocks(const BlackStartInput& in);

}  // namespace gei::milp
