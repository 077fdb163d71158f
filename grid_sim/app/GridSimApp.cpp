#include "grid_sim/app/GridSimApp.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "common/core/ExitCode.h"
#include "common/lockstep/StepBarrier.h"
#include "common/scenario/ScenarioLoader.h"
#include "common/profiles/DayProfiles.h"
#include "common/core/Error.h"
#include "grid_sim/app/GridSimBus.h"
#include "grid_sim/app/GridSimCheckpoint.h"
#include "grid_sim/app/Recorder.h"
#include "grid_sim/app/RunSummary.h"
#include "common/io/CsvWriter.h"
#include "grid_sim/core/MeterCheck.h"
#include "grid_sim/core/Topology.h"
#include "grid_sim/physics/FeederPhysics.h"

namespace gei::gridsim {

using namespace std::chrono;
using namespace gei::msg;
using lockstep::StepBarrier;

namespace {
std::string houseName(int id) { return "house_" + std::to_string(id); }
const std::string kUtility = "utility";

// This process's start (static initialization): start-up is also counted from here, since
// its own participants and endpoints (one participant per group of houses with unicast
// discovery) take seconds at scale, while the houses are starting too.
const auto kProcessStart = steady_clock::now();

// A resumed grid_sim joins once the dead one's participant lease (10 s) has run out.
constexpr double kResumeWaitS = 12;

int houseOf(const std::string& participant) {
  if (participant.rfind("house_", 0) != 0) return -1;
  try {
    return std::stoi(participant.substr(6));
  } catch (...) {
    return -1;
  }
}

// Seconds to milliseconds, to 0.01 ms (the summary's step-by-step phase times).
std::vector<double> inMilliseconds(const std::vector<double>& seconds) {
  std::vector<double> ms;
  for (double s : seconds) ms.push_back(std::round(s * 1e5) / 100.0);
  return ms;
}

// One run of the feeder as a state machine: start-up, then each step through its stages
// (the state at its start, the ranges, the plan applied, the operation, the interval
// computed, recorded), then the finish. Everything carried from step to step lives in
// `st_` (RunState.h), the topology, the physics and the summary: what the checkpoint
// saves after every step and a resumed grid_sim starts from.
class FeederRun {
 public:
  enum class Stage { kStartUp, kBeginStep, kRanges, kPlan, kOperation, kCompute, kRecord, kFinish, kStopped };

  FeederRun(const scenario::Scenario& s, const runtime::NodeOptions& options, const GridSimFaults& faults,
            spdlog::logger& log, GridSimBus& bus)
      : s_(s),
        options_(options),
        faults_(faults),
        log_(log),
        bus_(bus),
        profiles_(profiles::loadDayProfiles(s.profiles_dir)),
        gei_houses_(scenario::geiHouses(s)),
        out_dir_(options.out_dir.empty() ? std::string("results") : options.out_dir),
        state_path_(out_dir_ + "/grid_sim.state"),
        summary_(s),
        topology_(s),
        physics_(physics::FeederPhysics::fromScenario(s)) {}

  int run(const std::atomic<bool>& stop) {
    stop_ = &stop;
    wall_start_ = steady_clock::now();
    prepare();
    Stage stage = faults_.resume ? Stage::kBeginStep : Stage::kStartUp;
    while (true) {
      if (stop.load()) stage = Stage::kStopped;
      switch (stage) {
        case Stage::kStartUp: stage = startUp(); break;
        case Stage::kBeginStep: stage = beginStep(); break;
        case Stage::kRanges: stage = ranges(); break;
        case Stage::kPlan: stage = plan(); break;
        case Stage::kOperation: stage = operation(); break;
        case Stage::kCompute: stage = compute(); break;
        case Stage::kRecord: stage = recordStep(); break;
        case Stage::kFinish: return finish();
        case Stage::kStopped:
          log_.warn("interrupted; results so far are in {}", options_.out_dir);
          return kExitInterrupted;
      }
    }
  }

 private:
  // What one step works on between its stages.
  struct StepWork {
    int k = 0;
    SimSeconds t_k = 0;
    steady_clock::time_point t_step{}, t_operation{};  // its start, and its operation's
    std::vector<std::string> sync_closes;  // SSW closes left to the synchronizer this step
    std::map<int, std::pair<double, double>> meter;  // house -> (p, q) during the step
    std::vector<int> served;                         // houses served during the step
    std::vector<bool> blocks, switches;              // at the end of the step
    double served_kwh = 0;
  };

  // The run's state: fresh, or from the checkpoint of the grid_sim that died (--resume);
  // the recorder's files and frequency_check.csv, kept through the last recorded step.
  void prepare() {
    if (faults_.resume) {
      auto cp = loadCheckpoint(state_path_);
      if (cp.run.completed_step >= s_.steps() - 1)
        throw InputError(state_path_ + ": the run it belongs to was complete (step " +
                         std::to_string(cp.run.completed_step) + "); nothing to resume");
      topology_.setState(cp.topology);
      physics_.setState(std::move(cp.physics));
      summary_.setState(cp.summary);
      st_ = std::move(cp.run);
      log_.info("resuming run {} after step {} from {}", st_.run_id, st_.completed_step, state_path_);
      summary_.restarted("grid_sim", st_.completed_step + 1, "resumed after step " + std::to_string(st_.completed_step));
    } else {
      st_.run_id = (std::uint64_t{std::random_device{}()} << 32) ^ std::random_device{}();
      st_.f_shift.assign(s_.gfms.size(), 0.0);
      // The MPC's planned output per GFM this step (NaN without one): its planned step against
      // the output GridState reported, beside the realized one in frequency_check.csv.
      st_.planned_p_kw.assign(s_.gfms.size(), std::nan(""));
      st_.stated_mismatch_kw.assign(s_.gfms.size(), std::nan(""));
      // The plan's GFL PV set points (curtailment caps), kW; none until a plan says so.
      st_.pv_cap_kw.assign(s_.pvs.size(), std::numeric_limits<double>::infinity());
      st_.switches_before.assign(s_.switches.size(), false);
    }
    const std::optional<int> resume_through = faults_.resume ? std::optional<int>(st_.completed_step) : std::nullopt;
    recorder_ = std::make_unique<Recorder>(out_dir_, s_, resume_through);
    const std::vector<std::string> freq_header = {"step", "time", "gfm", "island", "tg_tied", "dp_kw", "shift_step_hz",
                                                  "sim_nadir_hz", "pred_nadir_hz", "sim_rocof_hz_s", "pred_rocof_hz_s",
                                                  "sim_qss_hz", "pred_qss_hz", "planned_dp_kw", "stated_mismatch_kw"};
    freq_csv_ = resume_through ? std::make_unique<io::CsvWriter>(out_dir_ + "/frequency_check.csv", freq_header, *resume_through)
                               : std::make_unique<io::CsvWriter>(out_dir_ + "/frequency_check.csv", freq_header);
    current_step_ = faults_.resume ? st_.completed_step : -1;  // samples of earlier steps come too late to count
    started_ = faults_.resume;                                // past the start-up: a "ready" is a restart
    // Counted before a resume, with what the readers count from now on.
    foreign_before_ = st_.foreign_seen;
    second_utility_before_ = st_.second_utility_seen;
  }

  // ---- the lockstep: samples, the barrier, the clock ----

  StepRecord& record(int k) {
    auto& r = records_[k];
    r.step = k;
    return r;
  }

  // Takes every waiting sample, validates it, keeps it by step, and feeds the barrier.
  void pump() {
    auto done = bus_.done_in.takeAll();
    for (auto& d : bus_.house_done_in.takeAll()) done.push_back(std::move(d));
    for (auto& d : done) {
      if (d.phase() == 0 && d.step() < 0) {
        // A "ready" seen before (the DDS history a resumed grid_sim gets) is no news.
        auto& seen = st_.last_hello[d.participant()];
        if (seen == d.note()) continue;
        seen = d.note();
      }
      if (const int id = houseOf(d.participant()); id >= 0 && d.phase() == 0 && started_) {
        // A house that says "ready" mid-run was restarted; "back" (or ready) from an
        // absent one: it is present again from the next step.
        if (d.step() < 0) {
          log_.warn("step {}: {} started again: {}", current_step_, d.participant(), d.note());
          summary_.restarted(d.participant(), current_step_, d.note());
        }
        returning_.insert(id);
      } else if (d.participant() == kUtility && d.phase() == 0 && d.step() < 0 && started_) {
        // A restarted utility: its plans are awaited again from the next phase 3.
        log_.warn("step {}: the utility started again: {}", current_step_, d.note());
        summary_.restarted(kUtility, current_step_, d.note());
        st_.utility_alive = true;
      }
      if (d.step() < current_step_) continue;
      // A "back" is a signal, not a result: when it lands in the step depends on timing.
      if (d.step() >= 0 && d.phase() != 0) record(d.step()).done.push_back(d);
      if (!barrier_.stepDone(d.participant(), d.step(), d.phase(), d.ok()))
        log_.debug("ignored StepDone {} step {} phase {}", d.participant(), d.step(), d.phase());
    }
    for (auto& m : bus_.meter_in.takeAll()) {
      if (const auto why = meterReadingProblem(s_, m.house_id(), m.step(), m.p_kw(), m.q_kvar()); !why.empty()) {
        log_.warn("rejected: {}", why);
        continue;
      }
      if (m.step() < current_step_ || st_.absent.count(m.house_id())) continue;  // too late: counted absent
      record(m.step()).meter[m.house_id()] = m;
      barrier_.sample(houseName(m.house_id()), m.step(), 4);
    }
    for (auto& p : bus_.plan_in.takeAll()) {
      if (p.step() < current_step_) continue;  // history a resumed grid_sim gets
      record(p.step()).plan = p;
      barrier_.sample(kUtility, p.step(), 3);
    }
    for (auto& r : bus_.range_in.takeAll())
      if (s_.house(r.house_id()) != nullptr && r.step() >= current_step_ && !st_.absent.count(r.house_id())) {
        record(r.step()).ranges[r.house_id()] = r;
        barrier_.sample(houseName(r.house_id()), r.step(), 2);
      }
    for (auto& chunk : bus_.dispatch_log_in.takeAll())
      if (chunk.step() >= current_step_) {
        auto& rec = record(chunk.step());
        rec.dispatch_chunks.insert(chunk.chunk());
        rec.dispatch_chunks_expected = chunk.chunks();
        for (auto& d : dds::unpackDispatchLog(chunk))
          if (s_.house(d.house_id()) != nullptr) rec.dispatch[d.house_id()] = d;
      }
  }

  std::vector<std::string> liveHouses() const {
    std::vector<std::string> names;
    for (const auto& h : s_.houses)
      if (!st_.absent.count(h.id)) names.push_back(houseName(h.id));
    return names;
  }

  // Waits for the barrier; returns false on stop. Declares missing houses absent.
  // Phase 2 and 4: a house's range / meter reading stands for its StepDone (it sends one
  // only to report a failure or a note); phase 3: the utility's StepDone and its plan.
  bool await(int k, int phase, std::vector<std::string> expected, lockstep::Completion completion, double deadline_s) {
    barrier_.begin(k, phase, expected, completion,
                   lockstep::Clock::now() + duration_cast<lockstep::Clock::duration>(duration<double>(deadline_s)));
    // Samples that arrived before the barrier began still count.
    if (k >= 0) {
      auto& r = record(k);
      for (const auto& [id, _] : r.ranges) barrier_.sample(houseName(id), k, 2);
      if (r.plan) barrier_.sample(kUtility, k, 3);
      for (const auto& [id, _] : r.meter) barrier_.sample(houseName(id), k, 4);
    }
    for (const auto& d : record(k).done) barrier_.stepDone(d.participant(), d.step(), d.phase(), d.ok());
    while (!stop_->load()) {
      bus_.bell.reset();
      pump();
      const auto state = barrier_.poll(lockstep::Clock::now());
      if (state == StepBarrier::State::kComplete) return true;
      if (state == StepBarrier::State::kTimedOut) {
        declareMissing(k, phase);
        return true;
      }
      // Each missing participant sends at least one sample: fewer cannot complete the phase.
      bus_.bell.waitFor(barrier_.missing().size(),
                        std::min(barrier_.deadline(), lockstep::Clock::now() + milliseconds(100)));
    }
    return false;
  }

  void declareMissing(int k, int phase) {
    for (const auto& m : barrier_.missing()) {
      log_.error("step {} phase {}: {} missing at the deadline ({}); going on without it", k, phase, m.participant,
                 m.reason);
      const int id = houseOf(m.participant);
      if (id >= 0) {
        st_.absent.insert(id);
        summary_.absent(id, k, "missing at phase " + std::to_string(phase) + ": " + m.reason);
        if (phase == 4) {
          // Its go-ahead went out before: a restarted house must not operate the step now.
          MeterStatus ms;
          ms.house_id(id);
          ms.step(k);
          ms.absent(true);
          bus_.status_out.write(ms);
        }
      } else if (m.participant == kUtility) {
        st_.utility_alive = false;
      }
    }
  }

  // Once the phase's clock is out: said in the log (a launcher acts on the Discovery
  // Server in a chosen phase by it), and the fault injection (--crash-at: kill -9 of itself).
  void clockOut(int k, int phase, steady_clock::time_point writing_since) {
    static const char* const kPhaseNames[] = {"", "", "ranges", "plan", "operation"};
    log_.info("step {} {}: clock out, {:.1f} ms into the phase", k, kPhaseNames[phase],
              duration<double, std::milli>(steady_clock::now() - writing_since).count());
    if (k != faults_.crash_step || phase != faults_.crash_phase) return;
    log_.warn("step {} phase {}: --crash-at: killing itself", k, phase);
    log_.flush();
    std::raise(SIGKILL);
  }

  void publishClock(int k, int phase) {
    SimClock c;
    c.step(k);
    c.sim_time_s(s_.stepTime(std::max(k, 0)));
    c.dt_s(s_.dt_s);
    c.horizon(s_.horizon);
    c.phase(phase);
    c.total_steps(s_.steps());
    c.absent_houses(std::vector<int32_t>(st_.absent.begin(), st_.absent.end()));
    c.run_id(st_.run_id);
    bus_.publishClock(c);
    if (k >= 0) record(k).clocks.push_back(c);
  }

  // ---- the stages ----

  // Every participant says it is ready (its entities exist). A resumed grid_sim finds them
  // running: the step it re-opens waits for them at its barrier deadlines.
  Stage startUp() {
    std::vector<std::string> everyone = liveHouses();
    everyone.push_back(kUtility);
    log_.info("waiting for {} participants (deadline {:.0f} s)", everyone.size(), s_.runtime.startup_deadline_s);
    const auto t_start = steady_clock::now();
    if (!await(-1, 0, everyone, lockstep::Completion::kStepDone, s_.runtime.startup_deadline_s)) return Stage::kStopped;
    st_.startup_s = duration<double>(steady_clock::now() - t_start).count();
    st_.startup_since_launch_s = duration<double>(steady_clock::now() - kProcessStart).count();
    log_.info("all participants ready after {:.2f} s, {:.2f} s after grid_sim started ({} absent)", st_.startup_s,
              st_.startup_since_launch_s, st_.absent.size());
    return s_.steps() > 0 ? Stage::kBeginStep : Stage::kFinish;
  }

  // 1. The state at the start of the step, out on GridState.
  Stage beginStep() {
    if (!started_) {
      started_ = true;
      returning_.clear();
    }
    w_ = StepWork{};
    w_.k = st_.completed_step + 1;
    w_.t_step = steady_clock::now();
    w_.t_k = s_.stepTime(w_.k);
    const int k = w_.k;
    current_step_ = k;
    bus_.bell.reset();
    pump();
    // Houses that said they are back are present from this step.
    for (int id : returning_)
      if (st_.absent.erase(id)) {
        log_.info("step {}: house {} is back", k, id);
        summary_.back(id, k);
      }
    returning_.clear();
    topology_.setTgAvailable(w_.t_k >= s_.tg.returns_at_s);
    auto& rec = record(k);

    GridState g;
    g.step(k);
    g.sim_time_s(w_.t_k);
    g.tg_available(topology_.tgAvailable());
    g.tg_connected(topology_.tgConnected());
    for (size_t i = 0; i < s_.switches.size(); ++i) {
      SwitchState w;
      w.name(s_.switches[i].name);
      w.closed(topology_.switchClosed(static_cast<int>(i)));
      g.switches().push_back(w);
    }
    for (size_t b = 0; b < s_.blocks.size(); ++b) {
      BlockState bs;
      bs.name(s_.blocks[b].name);
      bs.energized(topology_.blockEnergized(static_cast<int>(b)));
      bs.island(topology_.island(static_cast<int>(b)));
      g.blocks().push_back(bs);
    }
    // The GFMs and voltages as the last interval left them (before the first: at rest).
    const auto& last = physics_.last();
    for (size_t i = 0; i < s_.gfms.size(); ++i) {
      GfmState m;
      m.name(s_.gfms[i].name);
      m.f_hz(60.0);
      m.nadir_hz(60.0);
      m.energy_kwh(physics_.energyKwh(static_cast<int>(i)));
      m.tripped(topology_.gfmTripped(static_cast<int>(i)));
      m.soc(m.energy_kwh() / s_.gfms[i].e_max_kwh);
      if (i < last.gfms.size()) {
        const auto& gs = last.gfms[i];
        m.p_kw(gs.p_kw);
        m.q_kvar(gs.q_kvar);
        m.loss_kw(gs.loss_kw);
        m.f_hz(gs.f_hz);
        m.rocof_hz_s(gs.sim_rocof_hz_s);
        m.nadir_hz(gs.f_min_hz);
      }
      g.gfms().push_back(m);
    }
    for (const auto& v : last.voltages) {
      BusVoltage bv;
      bv.bus(v.bus);
      bv.phase(v.phase);
      bv.v_pu(v.v_pu);
      g.voltages().push_back(bv);
    }
    const auto served_before = topology_.servedHouses();
    g.served_houses(std::vector<int32_t>(served_before.begin(), served_before.end()));
    bus_.grid_out.write(g);
    rec.grid = g;
    return Stage::kRanges;
  }

  // 2. Ranges.
  Stage ranges() {
    const auto t0 = steady_clock::now();
    publishClock(w_.k, 2);
    clockOut(w_.k, 2, t0);
    if (!await(w_.k, 2, liveHouses(), lockstep::Completion::kSample, s_.runtime.phase_deadline_s)) return Stage::kStopped;
    st_.timed(2, duration<double>(steady_clock::now() - t0).count());
    return Stage::kPlan;
  }

  // 3. The plan, applied through the interlocks.
  Stage plan() {
    const auto t0 = steady_clock::now();
    publishClock(w_.k, 3);
    clockOut(w_.k, 3, t0);
    if (st_.utility_alive &&
        !await(w_.k, 3, {kUtility}, lockstep::Completion::kStepDoneAndSample, s_.runtime.plan_deadline_s))
      return Stage::kStopped;
    st_.timed(3, duration<double>(steady_clock::now() - t0).count());
    auto& rec = record(w_.k);
    if (rec.plan) applyPlan(*rec.plan, rec);
    else log_.warn("step {}: no ControlPlan; keeping the present state", w_.k);
    for (const auto& [subject, reason] : rec.refusals) log_.warn("step {}: refused {}: {}", w_.k, subject, reason);
    summary_.refused(static_cast<int>(rec.refusals.size()));
    return Stage::kOperation;
  }

  void applyPlan(const ControlPlan& p, StepRecord& rec) {
    st_.policy = p.policy();
    st_.plan_solve_s.push_back(p.solve_s());
    st_.plan_gap.push_back(p.gap());
    st_.plan_repairs += p.repairs();
    st_.plan_fallbacks += p.fallback() ? 1 : 0;
    std::vector<std::string> closes;
    for (const auto& c : p.switches()) {
      if (c.close()) closes.push_back(c.name());
      else rec.refusals.push_back({c.name(), "opening a switch is not part of black start"});
    }
    // In order; a close that joins two live islands waits for the synchronizer,
    // which acts inside the interval once the new set points have settled (compute()).
    const auto sync_check = [&](int i) { return physics_.syncCheck(i, topology_); };
    for (const auto& name : closes) {
      if (topology_.joinsTwoIslands(topology_.switchIndex(name))) {
        w_.sync_closes.push_back(name);
        continue;
      }
      for (const auto& r : topology_.closeSwitches({name}, sync_check)) rec.refusals.push_back({r.subject, r.reason});
    }
    std::vector<int> pickups;
    for (int id : p.served_houses()) {
      if (st_.absent.count(id)) rec.refusals.push_back({"house " + std::to_string(id), "house absent"});
      else pickups.push_back(id);
    }
    for (const auto& r : topology_.pickUp(pickups)) rec.refusals.push_back({r.subject, r.reason});
    std::fill(st_.planned_p_kw.begin(), st_.planned_p_kw.end(), std::nan(""));
    std::fill(st_.stated_mismatch_kw.begin(), st_.stated_mismatch_kw.end(), std::nan(""));
    for (const auto& sp : p.gfms())
      for (size_t i = 0; i < s_.gfms.size(); ++i) {
        if (s_.gfms[i].name != sp.name()) continue;
        if (std::isfinite(sp.f_shift_hz())) st_.f_shift[i] = sp.f_shift_hz();
        if (p.policy() == "mpc") st_.planned_p_kw[i] = sp.p_kw();
        if (sp.mismatch_kw() >= 0) st_.stated_mismatch_kw[i] = sp.mismatch_kw();
      }
    for (const auto& pv : p.pvs())
      for (size_t i = 0; i < s_.pvs.size(); ++i)
        if (s_.pvs[i].name == pv.name() && std::isfinite(pv.p_max_kw()) && pv.p_max_kw() >= 0) st_.pv_cap_kw[i] = pv.p_max_kw();
  }

  // 4. Operation. A house's MeterStatus (energized or not during this step) is its
  // go-ahead; the phase-4 clock goes to the utility only (ClockPartitions.h).
  Stage operation() {
    const int k = w_.k;
    auto& rec = record(k);
    const auto t0 = steady_clock::now();
    w_.t_operation = t0;
    for (const auto& h : s_.houses) {
      MeterStatus ms;
      ms.house_id(h.id);
      ms.step(k);
      ms.energized(topology_.houseServed(h.id));
      ms.absent(st_.absent.count(h.id) > 0);
      // The smart meter's voltage from the last AC solution (1.0 before its bus has one).
      ms.voltage_pu(ms.energized() ? physics_.voltagePu(h.bus, h.phases.empty() ? 1 : h.phases.front()).value_or(1.0) : 0.0);
      bus_.status_out.write(ms);
      rec.status[h.id] = ms;
    }
    publishClock(k, 4);
    clockOut(k, 4, t0);
    if (!await(k, 4, liveHouses(), lockstep::Completion::kSample, s_.runtime.phase_deadline_s)) return Stage::kStopped;
    st_.timed(4, duration<double>(steady_clock::now() - t0).count());
    return Stage::kCompute;
  }

  // 5. What happens during the step: the synchronizer's closes, the VSG dynamics and the
  // AC power flow of the interval, the GFMs' energy floors.
  Stage compute() {
    const int k = w_.k;
    const auto t_k = w_.t_k;
    auto& rec = record(k);
    for (const auto& [id, m] : rec.meter)
      if (!st_.absent.count(id)) {
        w_.meter[id] = {m.p_kw(), m.q_kvar()};
        st_.last_p_kw[id] = m.p_kw();
      }
    for (int id : st_.absent)
      summary_.absentStep(id, topology_.houseServed(id), std::max(0.0, st_.last_p_kw[id]) * s_.dt_s / 3600.0);
    std::vector<double> pv_kw;
    for (size_t i = 0; i < s_.pvs.size(); ++i)
      pv_kw.push_back(std::min(st_.pv_cap_kw[i], scenario::pvAvailableKw(s_.pvs[i], profiles_.ghiWm2(t_k))));
    const auto t_phys = steady_clock::now();
    // The synchronizer closes each tie at its instant within the interval (or refuses).
    int sync_refused = 0;
    for (const auto& c : physics_.synchronize(topology_, w_.sync_closes, w_.meter, pv_kw, st_.f_shift, s_.dt_s)) {
      if (c.closed) {
        log_.info("step {}: {}", k, c.reason);
        st_.sync_closes_done.push_back({{"switch", c.switch_name}, {"step", k}, {"time", formatClock(t_k)},
                                        {"after_s", c.t_close_s}, {"angle_deg", c.angle_deg}, {"slip_hz", c.slip_hz},
                                        {"bias_hz", c.bias_hz}});
        continue;
      }
      rec.refusals.push_back({c.switch_name, c.reason});
      log_.warn("step {}: refused {}: {}", k, c.switch_name, c.reason);
      ++sync_refused;
    }
    summary_.refused(sync_refused);
    // The plan's step as the MPC counts it: from the output a lossless flow gives now.
    std::vector<double> planned_dp_kw(s_.gfms.size(), std::nan(""));
    for (size_t i = 0; i < s_.gfms.size(); ++i) {
      const auto& last = physics_.last().gfms;
      planned_dp_kw[i] = st_.planned_p_kw[i] - (i < last.size() ? last[i].p_kw - last[i].loss_kw : 0.0);
    }
    const auto& ph = physics_.advance(topology_, w_.meter, pv_kw, st_.f_shift, s_.dt_s);
    st_.physics_s += duration<double>(steady_clock::now() - t_phys).count();
    if (!ph.ac_converged) log_.error("step {}: {}", k, ph.ac_message);
    for (const auto& note : ph.notes) log_.warn("step {}: {}", k, note);
    for (const auto& gp : ph.gfms)
      if (gp.over_rating) log_.warn("step {}: {}", k, gp.rating_reason);
    st_.phys_sum.add(k, t_k, ph);
    st_.phys_sum.addMismatch(ph, planned_dp_kw, st_.stated_mismatch_kw);
    auto& freq_csv = *freq_csv_;
    for (size_t i = 0; i < ph.gfms.size(); ++i) {
      const auto& gp = ph.gfms[i];
      freq_csv << k << formatClock(t_k) << gp.name << gp.island << gp.tg_tied << gp.dp_kw << gp.shift_step_hz << gp.sim_nadir_hz
               << gp.pred_nadir_hz << gp.sim_rocof_hz_s << gp.pred_rocof_hz_s << gp.sim_qss_hz << gp.pred_qss_hz
               << planned_dp_kw[i] << st_.stated_mismatch_kw[i];
      freq_csv.endRow();
    }
    freq_csv.flush();
    // Restored load: energy the grid delivered to served houses (a house exporting
    // receives none); the signed net energy is kept beside it.
    double net_kwh = 0;
    w_.served = topology_.servedHouses();
    for (int id : w_.served)
      if (w_.meter.count(id)) {
        w_.served_kwh += std::max(0.0, w_.meter[id].first) * s_.dt_s / 3600.0;
        net_kwh += w_.meter[id].first * s_.dt_s / 3600.0;
      }
    st_.net_served_kwh += net_kwh;
    w_.blocks.assign(s_.blocks.size(), false);
    w_.switches.assign(s_.switches.size(), false);
    for (size_t b = 0; b < w_.blocks.size(); ++b) w_.blocks[b] = topology_.blockEnergized(static_cast<int>(b));
    for (size_t i = 0; i < w_.switches.size(); ++i) w_.switches[i] = topology_.switchClosed(static_cast<int>(i));
    summary_.step(k, w_.blocks, w_.switches, topology_.tgConnected(), static_cast<int>(w_.served.size()), w_.served_kwh);
    if (const int n = secondUtilitySamples(); n > st_.second_utility_seen) {
      log_.warn("step {}: {} samples from a second utility refused (participant {}): one utility at a time", k,
                n - st_.second_utility_seen, bus_.lastRefusedUtility());
      st_.second_utility_seen = n;
    }
    if (const int n = foreignSamples(); n > st_.foreign_seen) {
      log_.warn("step {}: {} samples dropped: they came on one house's topic under another house's id", k,
                n - st_.foreign_seen);
      st_.foreign_seen = n;
    }
    // A GFM whose battery reached its floor trips at the end of the interval: its island
    // goes dark from the next step unless another source feeds it.
    for (int gi = 0; gi < static_cast<int>(s_.gfms.size()); ++gi) {
      const double floor_kwh = s_.gfms[gi].soc_min * s_.gfms[gi].e_max_kwh;
      if (topology_.gfmTripped(gi) || physics_.energyKwh(gi) > floor_kwh + 1e-9) continue;
      const auto opened = topology_.tripGfm(gi);
      std::string names;
      for (const auto& n : opened) names += (names.empty() ? "" : ", ") + n;
      log_.warn("step {} {}: GFM {} tripped: its battery is at {:.3f} kWh, its floor {:.3f} kWh (soc_min {}){}", k,
                formatClock(t_k), s_.gfms[gi].name, physics_.energyKwh(gi), floor_kwh, s_.gfms[gi].soc_min,
                opened.empty() ? std::string{} : "; the switches of its dark island open: " + names);
      st_.gfm_trips.push_back(
          {{"gfm", s_.gfms[gi].name}, {"step", k}, {"time", formatClock(t_k + s_.dt_s)}, {"switches_opened", opened}});
    }
    return Stage::kRecord;
  }

  // 6. The step recorded, told to viewers in aggregate, checkpointed; then the next one.
  Stage recordStep() {
    const int k = w_.k;
    auto& rec = record(k);
    // The recorder waits (briefly) for the ranges and dispatches of this step, which
    // travel between the other nodes, so that the files do not depend on timing.
    const auto rec_deadline = steady_clock::now() + seconds(5);
    while (steady_clock::now() < rec_deadline && !stop_->load()) {
      bus_.bell.reset();
      pump();
      size_t expected_ranges = 0;
      for (const auto& h : s_.houses) expected_ranges += st_.absent.count(h.id) ? 0 : 1;
      if (rec.ranges.size() >= expected_ranges && (!st_.utility_alive || rec.dispatchComplete())) break;
      bus_.bell.waitFor(1, steady_clock::now() + milliseconds(20));
    }
    if (st_.utility_alive && rec.plan && !rec.dispatchComplete())
      log_.warn("step {}: DispatchSignal.csv lacks dispatches: {} of {} DispatchLog chunks arrived", k,
                rec.dispatch_chunks.size(), std::max(rec.dispatch_chunks_expected, 1));
    recorder_->record(rec);
    recorder_->recordHouses(rec, gei_houses_, w_.served);
    publishEvents(rec);
    log_.info("step {}/{} {}: {} blocks energized, {} houses served, {:.1f} kWh", k + 1, s_.steps(), formatClock(w_.t_k),
              std::count(w_.blocks.begin(), w_.blocks.end(), true), w_.served.size(), w_.served_kwh);
    records_.erase(k);
    st_.steps_wall_s += duration<double>(steady_clock::now() - w_.t_step).count();
    st_.completed_step = k;
    try {
      saveCheckpoint(state_path_, {st_, topology_.state(), physics_.state(), summary_.state()});
    } catch (const InputError& e) {
      log_.error("step {}: the checkpoint was not saved ({})", k, e.what());
    }
    if (s_.runtime.pacing_s > 0) {
      // A live demo's step: pacing_s from the start of its operation.
      const auto until = w_.t_operation + duration_cast<steady_clock::duration>(duration<double>(s_.runtime.pacing_s));
      while (steady_clock::now() < until && !stop_->load()) std::this_thread::sleep_for(milliseconds(50));
    }
    return k + 1 < s_.steps() ? Stage::kBeginStep : Stage::kFinish;
  }

  // The step in aggregate, for viewers (they read no house topic).
  void publishEvents(const StepRecord& rec) {
    const int k = w_.k;
    GridEvents ev;
    ev.step(k);
    ev.sim_time_s(w_.t_k);
    ev.houses_served(static_cast<int32_t>(w_.served.size()));
    ev.gei_houses_served(static_cast<int32_t>(std::count_if(w_.served.begin(), w_.served.end(), [&](int id) {
      return std::find(gei_houses_.begin(), gei_houses_.end(), id) != gei_houses_.end();
    })));
    st_.restored_so_far_kwh += w_.served_kwh;
    st_.refused_so_far += static_cast<int>(rec.refusals.size());
    ev.restored_kwh(st_.restored_so_far_kwh);
    ev.refused_commands(st_.refused_so_far);
    ev.absent_houses(std::vector<int32_t>(st_.absent.begin(), st_.absent.end()));
    std::vector<std::string> what;
    for (size_t i = 0; i < w_.switches.size(); ++i)
      if (w_.switches[i] && !st_.switches_before[i]) what.push_back("switch " + s_.switches[i].name + " closed");
    for (const auto& c : st_.sync_closes_done) {
      if (c["step"] != k) continue;
      const int i = topology_.switchIndex(c["switch"].get<std::string>());
      const bool to_tg = i >= 0 && (s_.switches[i].block_a == s_.tg.block || s_.switches[i].block_b == s_.tg.block);
      what.push_back("SSW " + c["switch"].get<std::string>() + " synchronized " +
                     fmt::format("{:.1f}", c["after_s"].get<double>()) + " s into the step: " +
                     (to_tg ? "tied to the transmission grid" : "islands merged"));
    }
    if (topology_.tgConnected() && !st_.tg_before) what.push_back("feeder resynchronized with the transmission grid");
    for (const auto& [subject, reason] : rec.refusals) what.push_back("refused " + subject + ": " + reason);
    for (int id : st_.absent)
      if (!st_.absent_before.count(id)) what.push_back("house " + std::to_string(id) + " absent");
    for (const auto& t : st_.gfm_trips)
      if (t["step"] == k) {
        std::string w = "GFM " + t["gfm"].get<std::string>() + " tripped at its energy floor";
        for (const auto& n : t.value("switches_opened", nlohmann::json::array())) w += "; switch " + n.get<std::string>() + " opened";
        what.push_back(w);
      }
    for (auto& w : what) {
      if (ev.events().size() >= 64) break;
      ev.events().push_back(w.substr(0, 200).c_str());
    }
    bus_.events_out.write(ev);
    recorder_->recordEvents(ev);
    st_.switches_before = w_.switches;
    st_.tg_before = topology_.tgConnected();
    st_.absent_before = st_.absent;
  }

  int foreignSamples() { return foreign_before_ + bus_.foreignSamples(); }
  int secondUtilitySamples() const { return second_utility_before_ + bus_.secondUtilitySamples(); }

  // The final clock and summary.json.
  int finish() {
    publishClock(s_.steps(), 0);
    auto& x = summary_.extra();
    x["controller"] = st_.policy;
    x["gfm_trips"] = st_.gfm_trips;
    x["synchronized_closes"] = st_.sync_closes_done;
    x["foreign_key_samples"] = foreignSamples();
    x["second_utility_samples"] = secondUtilitySamples();
    if (st_.policy == "mpc" && !st_.plan_solve_s.empty()) {
      // Solver wall time is not reproducible run to run; it sits with the MPC's figures.
      auto sorted = st_.plan_solve_s;
      std::sort(sorted.begin(), sorted.end());
      const size_t n = sorted.size();
      const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
      x["mpc"] = {{"solves", n},
                  {"median_s", median},
                  {"max_s", sorted.back()},
                  {"max_gap", *std::max_element(st_.plan_gap.begin(), st_.plan_gap.end())},
                  {"repairs", st_.plan_repairs},
                  {"fallbacks", st_.plan_fallbacks}};
    }
    const auto& phys_sum = st_.phys_sum;
    const auto& v = phys_sum.violations;
    x["max_rocof_hz_per_s"] = phys_sum.max_rocof_hz_s;
    x["min_frequency_hz"] = phys_sum.min_frequency_hz;
    x["max_qss_deviation_hz"] = phys_sum.max_qss_deviation_hz;
    x["voltage_min_pu"] = phys_sum.any_voltage ? nlohmann::json(phys_sum.v_min_pu) : nlohmann::json(nullptr);
    x["voltage_max_pu"] = phys_sum.any_voltage ? nlohmann::json(phys_sum.v_max_pu) : nlohmann::json(nullptr);
    x["limit_violations"] = {{"total", v.total()}, {"voltage", v.voltage}, {"gfm_rating", v.gfm_rating},
                             {"frequency", v.frequency}, {"rocof", v.rocof}, {"qss", v.qss},
                             {"nadir", v.nadir}, {"soc", v.soc}};
    x["max_nadir_sim_minus_pred_hz"] = phys_sum.max_nadir_diff_hz;
    x["max_rocof_sim_minus_pred_hz_per_s"] = phys_sum.max_rocof_diff_hz_s;
    // How the realized island steps kept the plan's stated mismatch (StepMismatch.h).
    x["step_mismatch"] = {{"island_steps", phys_sum.mismatch_island_steps},
                          {"beyond_stated", phys_sum.mismatch_beyond_stated},
                          {"largest_kw", phys_sum.mismatch_largest_kw},
                          {"largest_of_stated", phys_sum.mismatch_largest_of_stated}};
    x["ac_failures"] = phys_sum.ac_failures;
    x["limits"] = {{"rocof_hz_per_s", s_.limits.rocof_hz_per_s},
                   {"frequency_min_hz", s_.limits.frequency_min_hz},
                   {"frequency_max_hz", s_.limits.frequency_max_hz},
                   {"nadir_max_deviation_hz", s_.limits.nadir_max_deviation_hz},
                   {"qss_max_deviation_hz", s_.limits.qss_max_deviation_hz},
                   {"voltage_min_pu", s_.limits.voltage_min_pu},
                   {"voltage_max_pu", s_.limits.voltage_max_pu}};
    nlohmann::json blocks = nlohmann::json::object(), types = nlohmann::json::object();
    for (const auto& w : s_.switches) {
      blocks[w.name] = {s_.blocks[w.block_a].name, s_.blocks[w.block_b].name};
      types[w.name] = w.type == scenario::SwitchType::kSsw ? "SSW" : "ESW";
    }
    x["switch_blocks"] = blocks;
    x["switch_types"] = types;
    x["islands_merged_at"] = phys_sum.merged_at ? nlohmann::json(formatClock(*phys_sum.merged_at)) : nlohmann::json(nullptr);
    x["net_served_energy_kwh"] = std::round(st_.net_served_kwh * 1000.0) / 1000.0;
    // Wall-clock figures (not reproducible run to run) are kept together under "timing".
    const auto total = [&](int phase) {
      return std::accumulate(st_.phase_step_s[phase].begin(), st_.phase_step_s[phase].end(), 0.0);
    };
    x["timing"] = {{"startup_s", st_.startup_s},
                   {"startup_since_launch_s", st_.startup_since_launch_s},
                   {"phase_wall_s", {{"ranges", total(2)}, {"plan", total(3)}, {"operation", total(4)}}},
                   {"phase_step_ms", {{"ranges", inMilliseconds(st_.phase_step_s[2])},
                                      {"plan", inMilliseconds(st_.phase_step_s[3])},
                                      {"operation", inMilliseconds(st_.phase_step_s[4])}}},
                   {"physics_s", st_.physics_s},
                   {"steps_wall_s", st_.steps_wall_s},
                   {"physics_per_step_s", s_.steps() > 0 ? st_.physics_s / s_.steps() : 0.0}};
    summary_.write(out_dir_ + "/summary.json", duration<double>(steady_clock::now() - wall_start_).count());
    log_.info("run finished; summary in {}/summary.json", out_dir_);
    // Give reliable delivery of the final clock a moment before the participant goes.
    std::this_thread::sleep_for(milliseconds(500));
    return kExitOk;
  }

  const scenario::Scenario& s_;
  const runtime::NodeOptions& options_;
  const GridSimFaults& faults_;
  spdlog::logger& log_;
  GridSimBus& bus_;
  const std::atomic<bool>* stop_ = nullptr;
  steady_clock::time_point wall_start_{};
  const profiles::DayProfiles profiles_;
  const std::vector<int> gei_houses_;
  const std::string out_dir_, state_path_;
  RunSummary summary_;
  Topology topology_;
  physics::FeederPhysics physics_;
  RunState st_;
  std::unique_ptr<Recorder> recorder_;
  std::unique_ptr<io::CsvWriter> freq_csv_;
  StepBarrier barrier_;
  std::map<int, StepRecord> records_;  // by step
  std::set<int> returning_;            // absent houses that said they are back: present from the next step
  int current_step_ = -1;              // samples of earlier steps come too late to count
  bool started_ = false;               // past the start-up: a "ready" is a restart
  int foreign_before_ = 0, second_utility_before_ = 0;
  StepWork w_;
};
}  // namespace

GridSimApp::GridSimApp(const runtime::NodeOptions& options, scenario::Scenario scenario,
                       std::shared_ptr<spdlog::logger> log, GridSimFaults faults)
    : options_(options), scenario_(std::move(scenario)), log_(std::move(log)), faults_(faults) {}

int GridSimApp::run(const std::atomic<bool>& stop) {
  if (faults_.resume) {
    // The dead grid_sim's participant must be gone from every house first (its 10 s lease,
    // data/dds/gei_qos.xml): joining while it is still there, on the same ports, left some
    // houses' writers never matched to the new readers (2 and 4 of 85 houses in two
    // default runs; none when resumed after the lease).
    log_->info("resuming: waiting {:.0f} s for the previous grid_sim's lease to run out", kResumeWaitS);
    const auto until = steady_clock::now() + duration_cast<steady_clock::duration>(duration<double>(kResumeWaitS));
    while (steady_clock::now() < until && !stop.load()) std::this_thread::sleep_for(milliseconds(100));
    if (stop.load()) return kExitInterrupted;
  }
  const dds::ParticipantOptions me{options_.domain_id, "grid_sim", options_.qos_file};
  GridSimBus bus(me, scenario_.houseIds());
  log_->info("DDS: {}; the houses' topics on {} participant(s)", bus.participant.description(), bus.houses.all().size());
  FeederRun run(scenario_, options_, faults_, *log_, bus);
  return run.run(stop);
}

}  // namespace gei::gridsim
