#pragma once
// What happens on the feeder during one interval, given the topology: the VSG frequency
// dynamics of every island (common/dynamics), the AC power flow of every island
// (grid_sim/powerflow) and the limit checks. Replaces the topology-level IslandBalance.
//
// Per interval (advance):
//  1. Islands are the topology's. Each GFM carries its island's dynamic state (frequency,
//     droop-loop power, voltage phase against a 60 Hz reference) from the last interval.
//     An island tied to the TG runs at 60 Hz with phase 0 (the TG is the angle reference).
//  2. A first AC solution with the GFMs' algebraic QSS shares gives each island's total
//     source power (house meters - PV + losses): the island's demand for the dynamics.
//  3. The dynamics: one load step at t = 0 from the last interval's state to that demand,
//     simulated over the interval (RK4, 5 ms). Islands that synchronize() tied inside
//     the interval run apart up to the synchronizer's instant, with the demands of the
//     AC solution before the close, and as one after it (IntervalIslands.h); GFMs tied
//     without the synchronizer (syncCheck) are merged at t = 0.
//  4. The final AC solution: in each GFM island one GFM (the largest, first on a tie) is
//     the voltage source at v_ref with the island's phase as its angle, the others inject
//     their simulated end-of-interval power (and a rating share of the island's Q, as a
//     Q-V droop would); a TG-tied island has the TG at the feeder's source bus. Houses
//     are injections at their bus split equally over their phases, PVs over their bus's
//     phases; the feeder's own loads and its capacitor banks are out of service (banks
//     are switched off for a black start; 600 kvar at bus 83 would swamp a 24.5 kVA GFM).
// Results of the interval are plain data (StepPhysics); a power flow that does not
// converge is counted and reported with its reason, and the step carries no voltages.
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/feeder/FeederModel.h"
#include "common/scenario/Scenario.h"
#include "grid_sim/core/Topology.h"
#include "grid_sim/physics/IntervalIslands.h"
#include "grid_sim/powerflow/PowerFlowNetwork.h"

namespace gei::physics {

struct PhysicsOptions {
  double sim_dt_s = 0.005;  // VSG integration step (<= 10 ms)
  // Auto-synchronizer slip (Hz) for an SSW whose sides run at (nearly) the same frequency:
  // a real synchronizer nudges the incoming side so the angle comes into the window.
  double assist_slip_hz = 0.05;
  bool capacitors_in_service = false;
  // Several GFMs in one island: solutions refining the followers' per-phase shares, and
  // the largest change (kVA) at which they stop.
  int follower_iterations = 6;
  double follower_tolerance_kva = 0.01;
  powerflow::PowerFlowOptions powerflow;
};

// One GFM over the interval. Frequencies in Hz; `pred_*` are VsgAlgebra's predictions
// for the realized power step dp_kw (the GFM's end output minus its last end output).
struct GfmPhysics {
  std::string name;
  int island = -1;          // topology island during the interval
  bool tg_tied = false;     // island joined to the TG (held at 60 Hz)
  double p_kw = 0;          // AC solution (dynamics' end power when the AC failed)
  double q_kvar = 0;
  // Its share (by rating, as the output) of what its island's sources supply beyond the
  // metered houses and PVs (the network's losses): what a lossless power flow leaves out
  // of p_kw (0 when tied to the TG).
  double loss_kw = 0;
  double f_shift_hz = 0;
  double f_start_hz = 60;   // at the interval start, after any merge
  double f_hz = 60;         // end of the interval (QSS)
  double f_min_hz = 60, f_max_hz = 60;
  double energy_kwh = 0;    // stored, after the interval
  double soc = 0;
  double delivered_kwh = 0; // simulated, over the interval (> 0 discharging)
  double dp_kw = 0;
  // Change of f_shift_hz at the interval start: a reference step, which the load-step
  // predictions do not cover (sim and pred then differ by its response).
  double shift_step_hz = 0;
  double sim_nadir_hz = 60;       // extreme frequency in the step's direction
  double sim_rocof_hz_s = 0;      // instantaneous, signed largest magnitude
  double sim_rocof_window_hz_s = 0;  // relay-style, 100 ms window
  double sim_qss_hz = 60;
  double pred_nadir_hz = 60;      // f_start + the closed form of the step and shift together (VsgResponse.h)
  double pred_rocof_hz_s = 0;     // its peak rate
  double pred_qss_hz = 60;        // synchronization / merged droop QSS
  bool over_rating = false;
  std::string rating_reason;      // when over_rating
  std::array<double, 3> p_phase_kw{}, q_phase_kvar{};  // per phase a, b, c (network solution)
};

struct NodePhysics {
  std::string bus;
  int phase = 0;
  double v_pu = 0;
  double angle_deg = 0;
};

// Counts over the interval (node-phases, GFMs).
struct ViolationCounts {
  int voltage = 0;     // node outside [voltage_min_pu, voltage_max_pu]
  int gfm_rating = 0;  // GFM beyond its per-phase rating
  int frequency = 0;   // GFM frequency left [frequency_min_hz, frequency_max_hz]
  int rocof = 0;       // |instantaneous RoCoF| beyond rocof_hz_per_s
  int qss = 0;         // |f_end - 60| beyond qss_max_deviation_hz
  int nadir = 0;       // |nadir - f_start| beyond nadir_max_deviation_hz
  int soc = 0;         // GFM state of charge below soc_min or above 1 (cannot absorb)
  int total() const { return voltage + gfm_rating + frequency + rocof + qss + nadir + soc; }
  ViolationCounts& operator+=(const ViolationCounts& o);
};

struct StepPhysics {
  std::vector<GfmPhysics> gfms;        // scenario order
  std::vector<NodePhysics> voltages;   // energized nodes, feeder order; empty if AC failed
  std::vector<double> pv_kw;           // PV output, scenario order (0 when de-energized)
  ViolationCounts violations;
  double tg_p_kw = 0, tg_q_kvar = 0;
  double loss_kw = 0;
  double v_min_pu = 0, v_max_pu = 0;   // over `voltages` (0 when none)
  bool ac_converged = true;
  int ac_iterations = 0;
  std::string ac_message;              // why, when not converged
  std::vector<std::string> notes;      // e.g. dynamics diverged
};

// One synchronizing close as synchronize() carried it out or refused it.
struct SyncOutcome {
  std::string switch_name;
  bool closed = false;
  double t_close_s = 0;   // into the interval
  double angle_deg = 0;   // difference at the close
  double slip_hz = 0;     // frequency difference at the close
  double bias_hz = 0;     // speed bias the incoming island had (0: none)
  std::string reason;     // how it closed, or why not
};

class FeederPhysics {
 public:
  FeederPhysics(const scenario::Scenario& s, feeder::FeederModel feeder, PhysicsOptions options = {});
  // Loads the scenario's feeder file.
  static FeederPhysics fromScenario(const scenario::Scenario& s, PhysicsOptions options = {});

  // Topology::SyncCheck for switch `switch_index`, an instant check: IEEE 1547
  // synchronism check with the scenario's limits on the frequencies at the end of the
  // last interval, the slip taken as constant over one step. Empty when it may close,
  // else the reason. A close it passes is merged at the interval start by advance().
  std::string syncCheck(int switch_index, const gridsim::Topology& topology) const;

  // The synchronizer of this interval. Each named SSW that ties two live islands, in
  // order, closes at the phase coincidence that follows the first instant of the
  // interval (10 ms samples) at which the slip, the voltage difference and the angle
  // difference are all inside the scenario's window (checkSswCloseOver), computed from
  // the two islands simulated apart under this interval's meter
  // readings, PV and shifts (the voltages from the last AC solution). When they would
  // settle slipping slower than assist_slip_hz and the angle never comes in, the
  // incoming island (the one without the TG, else the lighter) gets a speed bias
  // (a reference shift on its GFMs until the close) that makes them slip at that rate.
  // Closes the accepted ones in `topology`; the next advance() simulates them apart up
  // to their instant. A name that does not tie two live islands goes through syncCheck.
  std::vector<SyncOutcome> synchronize(gridsim::Topology& topology, const std::vector<std::string>& switch_names,
                                       const std::map<int, std::pair<double, double>>& meter,
                                       const std::vector<double>& pv_available_kw,
                                       const std::vector<double>& f_shift_hz, int dt_s);

  // One interval of dt_s. meter: (p_kw, q_kvar) drawn by house id (served houses count);
  // pv_available_kw by PV index; f_shift_hz by GFM index (missing = 0).
  const StepPhysics& advance(const gridsim::Topology& topology,
                             const std::map<int, std::pair<double, double>>& meter,
                             const std::vector<double>& pv_available_kw,
                             const std::vector<double>& f_shift_hz, int dt_s);

  const StepPhysics& last() const { return last_; }
  int acFailures() const { return ac_failures_; }
  // Stored energy by GFM index (initially soc_initial * e_max_kwh).
  double energyKwh(int gfm) const { return gfm_[gfm].energy_kwh; }
  // |V| at (bus, phase) in the last AC solution; nullopt when not energized there.
  std::optional<double> voltagePu(const std::string& bus, int phase) const;
  // The island frequency a GFM is at now (end of the last interval).
  double frequencyHz(int gfm) const { return gfm_[gfm].f_hz; }

  // What a GFM carries from one interval to the next.
  struct GfmCarry {
    double f_hz = 60;
    double p_m_kw = 0;
    double p_end_kw = 0;
    double phase_deg = 0;
    double energy_kwh = 0;
    double f_shift_hz = 0;
    int group = -1;  // lowest GFM index of its island last interval (-1: not yet run)
    bool tg_tied = false;
  };
  // Everything the next interval starts from, for a resumed grid_sim (the network itself
  // is set up again from the topology and the step's inputs).
  struct State {
    std::vector<GfmCarry> gfms;
    std::map<std::pair<std::string, int>, std::pair<double, double>> last_v;
    StepPhysics last;
    int ac_failures = 0;
  };
  State state() const { return {gfm_, last_v_, last_, ac_failures_}; }
  // Throws std::invalid_argument when the GFM count is not the scenario's.
  void setState(State st);

 private:
  struct SideView {
    double f_hz = 60, v_pu = 1, angle_deg = 0;
  };
  SideView side(int block, const std::string& bus, const gridsim::Topology& topology) const;
  void configureNetwork(const gridsim::Topology& topology);
  // An island of GFMs in this interval; groups: its GFMs by last interval's island.
  struct IslandRun {
    int island = -1;
    bool tg = false;
    std::vector<int> members;  // GFM indices
    struct Group {
      std::vector<int> gfms;
      dynamics::IslandState state;
      double phase_deg = 0;
    };
    std::vector<Group> groups;
    double phase_deg = 0;      // merged at the interval start
    int slack = -1;            // GFM index of the voltage source (GFM islands)
    double load_est_kw = 0, demand_kw = 0, q_total_kvar = 0;
  };
  // Steps 1-2 of advance(): the islands, the injections and the first AC solution.
  std::map<int, IslandRun> startIslands(const gridsim::Topology& topology,
                                        const std::map<int, std::pair<double, double>>& meter,
                                        const std::vector<double>& pv_available_kw,
                                        const std::vector<double>& f_shift_hz, StepPhysics& out);
  double shiftOf(const std::vector<double>& f_shift_hz, int g) const;
  // The run's groups as pieces merged at t = 0; returns the open piece.
  int addRun(IntervalIslands& islands, const IslandRun& run, const std::vector<double>& f_shift_hz) const;
  // Angle (deg) of a block's terminal bus against its island's voltage source in the last
  // AC solution: the network's drop, 0 without a solution there.
  double terminalOffsetDeg(const std::string& bus, const IslandRun* run) const;
  void setGfmInjection(int g, double p_kw, double q_kvar);
  powerflow::PowerFlowResult solvePowerFlow();

  const scenario::Scenario& s_;
  PhysicsOptions opt_;
  powerflow::PowerFlowNetwork net_;
  std::vector<GfmCarry> gfm_;
  std::map<std::pair<std::string, int>, std::pair<double, double>> last_v_;  // (bus, phase) -> |V|, angle
  StepPhysics last_;
  int ac_failures_ = 0;
  std::unique_ptr<IntervalIslands> pending_;  // synchronize()'s closes for the next advance()
};

}  // namespace gei::physics
