#include "grid_sim/app/GridSimApp.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "common/core/ExitCode.h"
#include "common/dds/ClockPartitions.h"
#include "common/dds/Endpoints.h"
#include "common/dds/WriterGate.h"
#include "common/dds/SampleQueue.h"
#include "common/lockstep/StepBarrier.h"
#include "common/scenario/ScenarioLoader.h"
#include "common/profiles/DayProfiles.h"
#include "common/core/Error.h"
#include "grid_sim/app/GridSimCheckpoint.h"
#include "grid_sim/app/Recorder.h"
#include "grid_sim/app/RunSummary.h"
#include "common/io/CsvWriter.h"
#include "grid_sim/core/MeterCheck.h"
#include "grid_sim/core/Topology.h"
#include "grid_sim/physics/FeederPhysics.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace gei::gridsim {

using namespace std::chrono;
using namespace gei::msg;
using lockstep::StepBarrier;

namespace {
std::string houseName(int id) { return "house_" + std::to_string(id); }
const std::string kUtility = "utility";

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
}  // namespace

GridSimApp::GridSimApp(const runtime::NodeOptions& options, scenario::Scenario scenario,
                       std::shared_ptr<spdlog::logger> log, GridSimFaults faults)
    : options_(options), scenario_(std::move(scenario)), log_(std::move(log)), faults_(faults) {}

int GridSimApp::run(const std::atomic<bool>& stop) {
  const auto wall_start = steady_clock::now();
  const auto& s = scenario_;
  const auto profiles = profiles::loadDayProfiles(s.profiles_dir);
  const auto gei_houses = scenario::geiHouses(s);

  const std::vector<int> house_ids = s.houseIds();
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
  dds::Participant participant(me);
  // The houses' topics: on this participant, or on one per group of houses (unicast
  // discovery, HouseParticipants.h), each with its own clock writer for its houses.
  dds::HouseParticipants houses(participant, me, house_ids);
  log_->info("DDS: {}; the houses' topics on {} participant(s)", participant.description(), houses.all().size());
  std::vector<std::unique_ptr<dds::Writer<SimClockPubSubType>>> clock_to_houses;
  for (auto* p : houses.all())
    clock_to_houses.push_back(std::make_unique<dds::Writer<SimClockPubSubType>>(
        *p, "SimClock", dds::EndpointOptions::inPartition(dds::kHouseClockPartition)));
  dds::Writer<SimClockPubSubType> clock_to_utility(participant, "SimClock", dds::EndpointOptions::inPartition(dds::kUtilityClockPartition));
  dds::Writer<GridStatePubSubType> grid_out(participant, "GridState");
  dds::Writer<GridEventsPubSubType> events_out(participant, "GridEvents");
  dds::HouseWriter<MeterStatusPubSubType> status_out(houses.ofHouse(), "MeterStatus", house_ids);
  // Every subscription is queued on the receive thread; this thread sleeps on `bell`.
  dds::Doorbell bell;
  // The hubs' StepDone, and each house's on its own topic (what a house writes is its own).
  dds::QueuedReader<dds::Reader<StepDonePubSubType>> done_in(bell, participant, "StepDone");
  dds::QueuedReader<dds::AllHousesReader<StepDonePubSubType>> house_done_in(bell, houses.ofHouse(), "StepDone", house_ids);
  dds::QueuedReader<dds::AllHousesReader<MeterReadingPubSubType>> meter_in(bell, houses.ofHouse(), "MeterReading", house_ids);
  dds::QueuedReader<dds::Reader<ControlPlanPubSubType>> plan_in(bell, participant, "ControlPlan");
  // The recorder's own subscriptions: what the houses and the utility tell each other.
  dds::QueuedReader<dds::AllHousesReader<FlexibilityRangePubSubType>> range_in(bell, houses.ofHouse(), "FlexibilityRange",
                                                                             house_ids);
  dds::QueuedReader<dds::AllHousesReader<DispatchSignalPubSubType>> dispatch_in(bell, houses.ofHouse(), "DispatchSignal",
                                                                               house_ids);
  // Plans and dispatches from one utility at a time (a restarted one is taken).
  const auto plan_gate = std::make_shared<dds::SingleParticipantGate>();
  // The utility writes dispatches from its participant of each house's group: a gate each.
  std::vector<std::shared_ptr<dds::SingleParticipantGate>> dispatch_gates;
  for (size_t i = 0; i < houses.all().size(); ++i) dispatch_gates.push_back(std::make_shared<dds::SingleParticipantGate>());
  plan_in.reader().setGate(plan_gate);
  dispatch_in.reader().setGates([&](int id) { return dispatch_gates[houses.indexOf(id)]; });
  const auto lastRefusedUtility = [&] {
    std::string last = plan_gate->lastRefused();
    for (const auto& g : dispatch_gates)
      if (last.empty()) last = g->lastRefused();
    return last;
  };

  const std::string out_dir = options_.out_dir.empty() ? std::string("results") : options_.out_dir;
  const std::string state_path = out_dir + "/grid_sim.state";
  RunSummary summary(s);
  Topology topology(s);
  auto physics = physics::FeederPhysics::fromScenario(s);
  // Everything carried from step to step (RunState.h); a resumed grid_sim takes it, the
  // topology, the physics and the summary so far from its checkpoint.
  RunState st;
  if (faults_.resume) {
    auto cp = loadCheckpoint(state_path);
    if (cp.run.completed_step >= s.steps() - 1)
      throw InputError(state_path + ": the run it belongs to was complete (step " + std::to_string(cp.run.completed_step) +
                       "); nothing to resume");
    topology.setState(cp.topology);
    physics.setState(std::move(cp.physics));
    summary.setState(cp.summary);
    st = std::move(cp.run);
    log_->info("resuming run {} after step {} from {}", st.run_id, st.completed_step, state_path);
    summary.restarted("grid_sim", st.completed_step + 1, "resumed after step " + std::to_string(st.completed_step));
  } else {
    st.run_id = (std::uint64_t{std::random_device{}()} << 32) ^ std::random_device{}();
    st.f_shift.assign(s.gfms.size(), 0.0);
    // The MPC's planned output per GFM this step (NaN without one): its planned step against
    // the output GridState reported, beside the realized one in frequency_check.csv.
    st.planned_p_kw.assign(s.gfms.size(), std::nan(""));
    st.stated_mismatch_kw.assign(s.gfms.size(), std::nan(""));
    // The plan's GFL PV set points (curtailment caps), kW; none until a plan says so.
    st.pv_cap_kw.assign(s.pvs.size(), std::numeric_limits<double>::infinity());
    st.switches_before.assign(s.switches.size(), false);
  }
  const std::optional<int> resume_through = faults_.resume ? std::optional<int>(st.completed_step) : std::nullopt;
  Recorder recorder(out_dir, s, resume_through);
  const std::vector<std::string> freq_header = {"step", "time", "gfm", "island", "tg_tied", "dp_kw", "shift_step_hz", "sim_nadir_hz",
                                                "pred_nadir_hz", "sim_rocof_hz_s", "pred_rocof_hz_s", "sim_qss_hz", "pred_qss_hz",
                                                "planned_dp_kw", "stated_mismatch_kw"};
  auto freq_csv_ptr = resume_through ? std::make_unique<io::CsvWriter>(out_dir + "/frequency_check.csv", freq_header, *resume_through)
                                     : std::make_unique<io::CsvWriter>(out_dir + "/frequency_check.csv", freq_header);
  io::CsvWriter& freq_csv = *freq_csv_ptr;
  auto& phys_sum = st.phys_sum;
  auto& physics_s = st.physics_s;
  auto& steps_wall_s = st.steps_wall_s;  // every step from its GridState to its record (pacing excluded)

  auto& absent = st.absent;     // houses declared missing at a barrier deadline
  std::set<int> returning;      // absent houses that said they are back: present from the next step
  auto& last_p_kw = st.last_p_kw;
  auto& last_hello = st.last_hello;
  int current_step = faults_.resume ? st.completed_step : -1;  // samples of earlier steps come too late to count
  bool started = faults_.resume;  // past the start-up: a "ready" is a restart
  // A house's checkpoint names the run it belongs to (a restarted house goes on only in it).
  const std::uint64_t run_id = st.run_id;
  auto& utility_alive = st.utility_alive;
  std::map<int, StepRecord> records;  // by step
  StepBarrier barrier;

  auto record = [&](int k) -> StepRecord& {
    auto& r = records[k];
    r.step = k;
    return r;
  };
  // Takes every waiting sample, validates it, keeps it by step, and feeds the barrier.
  auto pump = [&] {
    auto done = done_in.takeAll();
    for (auto& d : house_done_in.takeAll()) done.push_back(std::move(d));
    for (auto& d : done) {
      if (d.phase() == 0 && d.step() < 0) {
        // A "ready" seen before (the DDS history a resumed grid_sim gets) is no news.
        auto& seen = last_hello[d.participant()];
        if (seen == d.note()) continue;
        seen = d.note();
      }
      if (const int id = houseOf(d.participant()); id >= 0 && d.phase() == 0 && started) {
        // A house that says "ready" mid-run was restarted; "back" (or ready) from an
        // absent one: it is present again from the next step.
        if (d.step() < 0) {
          log_->warn("step {}: {} started again: {}", current_step, d.participant(), d.note());
          summary.restarted(d.participant(), current_step, d.note());
        }
        returning.insert(id);
      } else if (d.participant() == kUtility && d.phase() == 0 && d.step() < 0 && started) {
        // A restarted utility: its plans are awaited again from the next phase 3.
        log_->warn("step {}: the utility started again: {}", current_step, d.note());
        summary.restarted(kUtility, current_step, d.note());
        utility_alive = true;
      }
      if (d.step() < current_step) continue;
      // A "back" is a signal, not a result: when it lands in the step depends on timing.
      if (d.step() >= 0 && d.phase() != 0) record(d.step()).done.push_back(d);
      if (!barrier.stepDone(d.participant(), d.step(), d.phase(), d.ok()))
        log_->debug("ignored StepDone {} step {} phase {}", d.participant(), d.step(), d.phase());
    }
    for (auto& m : meter_in.takeAll()) {
      if (const auto why = meterReadingProblem(s, m.house_id(), m.step(), m.p_kw(), m.q_kvar()); !why.empty()) {
        log_->warn("rejected: {}", why);
        continue;
      }
      if (m.step() < current_step || absent.count(m.house_id())) continue;  // too late: counted absent
      record(m.step()).meter[m.house_id()] = m;
      barrier.sample(houseName(m.house_id()), m.step(), 4);
    }
    for (auto& p : plan_in.takeAll()) {
      if (p.step() < current_step) continue;  // history a resumed grid_sim gets
      record(p.step()).plan = p;
      barrier.sample(kUtility, p.step(), 3);
    }
    for (auto& r : range_in.takeAll())
      if (s.house(r.house_id()) != nullptr && r.step() >= current_step && !absent.count(r.house_id())) {
        record(r.step()).ranges[r.house_id()] = r;
        barrier.sample(houseName(r.house_id()), r.step(), 2);
      }
    for (auto& d : dispatch_in.takeAll())
      if (s.house(d.house_id()) != nullptr && d.step() >= current_step) record(d.step()).dispatch[d.house_id()] = d;
  };
  auto liveHouses = [&] {
    std::vector<std::string> names;
    for (const auto& h : s.houses)
      if (!absent.count(h.id)) names.push_back(houseName(h.id));
    return names;
  };
  // Waits for the barrier; returns false on stop. Declares missing houses absent.
  // Phase 2 and 4: a house's range / meter reading stands for its StepDone (it sends one
  // only to report a failure or a note); phase 3: the utility's StepDone and its plan.
  auto await = [&](int k, int phase, std::vector<std::string> expected, lockstep::Completion completion,
                   double deadline_s) {
    barrier.begin(k, phase, expected, completion, lockstep::Clock::now() + duration_cast<lockstep::Clock::duration>(duration<double>(deadline_s)));
    // Samples that arrived before the barrier began still count.
    if (k >= 0) {
      auto& r = record(k);
      for (const auto& [id, _] : r.ranges) barrier.sample(houseName(id), k, 2);
      if (r.plan) barrier.sample(kUtility, k, 3);
      for (const auto& [id, _] : r.meter) barrier.sample(houseName(id), k, 4);
    }
    for (const auto& d : record(k).done) barrier.stepDone(d.participant(), d.step(), d.phase(), d.ok());
    while (!stop.load()) {
      bell.reset();
      pump();
      const auto st = barrier.poll(lockstep::Clock::now());
      if (st == StepBarrier::State::kComplete) return true;
      if (st == StepBarrier::State::kTimedOut) {
        for (const auto& m : barrier.missing()) {
          log_->error("step {} phase {}: {} missing at the deadline ({}); going on without it", k, phase,
                      m.participant, m.reason);
          const int id = houseOf(m.participant);
          if (id >= 0) {
            absent.insert(id);
            summary.absent(id, k, "missing at phase " + std::to_string(phase) + ": " + m.reason);
            if (phase == 4) {
              // Its go-ahead went out before: a restarted house must not operate the step now.
              MeterStatus ms;
              ms.house_id(id);
              ms.step(k);
              ms.absent(true);
              status_out.write(ms);
            }
          } else if (m.participant == kUtility) {
            utility_alive = false;
          }
        }
        return true;
      }
      // Each missing participant sends at least one sample: fewer cannot complete the phase.
      bell.waitFor(barrier.missing().size(), std::min(barrier.deadline(), lockstep::Clock::now() + milliseconds(100)));
    }
    return false;
  };
  // Fault injection (--crash-at): kill -9 of itself once the phase's clock is out.
  const auto crashAt = [&](int k, int phase) {
    if (k != faults_.crash_step || phase != faults_.crash_phase) return;
    log_->warn("step {} phase {}: --crash-at: killing itself", k, phase);
    log_->flush();
    std::raise(SIGKILL);
  };
  auto publishClock = [&](int k, int phase) {
    SimClock c;
    c.step(k);
    c.sim_time_s(s.stepTime(std::max(k, 0)));
    c.dt_s(s.dt_s);
    c.horizon(s.horizon);
    c.phase(phase);
    c.total_steps(s.steps());
    c.absent_houses(std::vector<int32_t>(absent.begin(), absent.end()));
    c.run_id(run_id);
    clock_to_utility.write(c);
    if (dds::housesHearPhase(phase))
      for (auto& w : clock_to_houses) w->write(c);
    if (k >= 0) record(k).clocks.push_back(c);
  };

  // Start-up: every participant says it is ready (its entities exist). A resumed grid_sim
  // finds them running: the step it re-opens waits for them at its barrier deadlines.
  auto& startup_s = st.startup_s;
  if (!faults_.resume) {
    std::vector<std::string> everyone = liveHouses();
    everyone.push_back(kUtility);
    log_->info("waiting for {} participants (deadline {:.0f} s)", everyone.size(), s.runtime.startup_deadline_s);
    const auto t_start = steady_clock::now();
    if (!await(-1, 0, everyone, lockstep::Completion::kStepDone, s.runtime.startup_deadline_s)) return kExitInterrupted;
    startup_s = duration<double>(steady_clock::now() - t_start).count();
    log_->info("all participants ready after {:.2f} s ({} absent)", startup_s, absent.size());
  }
  started = true;
  returning.clear();

  auto& f_shift = st.f_shift;
  auto& gfm_trips = st.gfm_trips;                // {gfm, step, time out of service}
  auto& sync_closes_done = st.sync_closes_done;  // the synchronizer's closes
  auto& planned_p_kw = st.planned_p_kw;
  auto& stated_mismatch_kw = st.stated_mismatch_kw;
  auto& pv_cap_kw = st.pv_cap_kw;
  auto& net_served_kwh = st.net_served_kwh;
  auto& plan_solve_s = st.plan_solve_s;  // the utility's solver, per step
  auto& plan_gap = st.plan_gap;
  auto& plan_repairs = st.plan_repairs;
  auto& plan_fallbacks = st.plan_fallbacks;
  auto& phase_s = st.phase_s;
  auto& policy = st.policy;
  const auto sync_check = [&](int i) { return physics.syncCheck(i, topology); };
  std::vector<std::string> sync_closes;  // SSW closes left to the synchronizer this step
  // Samples on a house's topic under another house's id (dropped by the readers).
  // (with what was counted before a resume)
  const int foreign_before = st.foreign_seen, second_utility_before = st.second_utility_seen;
  const auto foreignSamples = [&] {
    return foreign_before + meter_in.reader().foreignSamples() + range_in.reader().foreignSamples() +
           house_done_in.reader().foreignSamples() + dispatch_in.reader().foreignSamples();
  };
  const auto secondUtilitySamples = [&] {
    int n = second_utility_before + plan_gate->refused();
    for (const auto& g : dispatch_gates) n += g->refused();
    return n;
  };
  auto& foreign_seen = st.foreign_seen;
  auto& second_utility_seen = st.second_utility_seen;
  // GridEvents: what changed since the last step, and the running totals.
  auto& switches_before = st.switches_before;
  auto& tg_before = st.tg_before;
  auto& absent_before = st.absent_before;
  auto& restored_so_far_kwh = st.restored_so_far_kwh;
  auto& refused_so_far = st.refused_so_far;
  for (int k = st.completed_step + 1; k < s.steps() && !stop.load(); ++k) {
    const auto t_step = steady_clock::now();
    const auto t_k = s.stepTime(k);
    current_step = k;
    bell.reset();
    pump();
    // Houses that said they are back are present from this step.
    for (int id : returning)
      if (absent.erase(id)) {
        log_->info("step {}: house {} is back", k, id);
        summary.back(id, k);
      }
    returning.clear();
    sync_closes.clear();
    topology.setTgAvailable(t_k >= s.tg.returns_at_s);
    auto& rec = record(k);

    // 1. The state at the start of the step.
    GridState g;
    g.step(k);
    g.sim_time_s(t_k);
    g.tg_available(topology.tgAvailable());
    g.tg_connected(topology.tgConnected());
    for (size_t i = 0; i < s.switches.size(); ++i) {
      SwitchState w;
      w.name(s.switches[i].name);
      w.closed(topology.switchClosed(static_cast<int>(i)));
      g.switches().push_back(w);
    }
    for (size_t b = 0; b < s.blocks.size(); ++b) {
      BlockState bs;
      bs.name(s.blocks[b].name);
      bs.energized(topology.blockEnergized(static_cast<int>(b)));
      bs.island(topology.island(static_cast<int>(b)));
      g.blocks().push_back(bs);
    }
    // The GFMs and voltages as the last interval left them (before the first: at rest).
    const auto& last = physics.last();
    for (size_t i = 0; i < s.gfms.size(); ++i) {
      GfmState m;
      m.name(s.gfms[i].name);
      m.f_hz(60.0);
      m.nadir_hz(60.0);
      m.energy_kwh(physics.energyKwh(static_cast<int>(i)));
      m.tripped(topology.gfmTripped(static_cast<int>(i)));
      m.soc(m.energy_kwh() / s.gfms[i].e_max_kwh);
      if (i < last.gfms.size()) {
        const auto& st = last.gfms[i];
        m.p_kw(st.p_kw);
        m.q_kvar(st.q_kvar);
        m.f_hz(st.f_hz);
        m.rocof_hz_s(st.sim_rocof_hz_s);
        m.nadir_hz(st.f_min_hz);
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
    const auto served_before = topology.servedHouses();
    g.served_houses(std::vector<int32_t>(served_before.begin(), served_before.end()));
    grid_out.write(g);
    rec.grid = g;

    // 2. Ranges.
    auto tp = steady_clock::now();
    publishClock(k, 2);
    crashAt(k, 2);
    if (!await(k, 2, liveHouses(), lockstep::Completion::kSample, s.runtime.phase_deadline_s)) break;
    phase_s[2] += duration<double>(steady_clock::now() - tp).count();

    // 3. Plan.
    tp = steady_clock::now();
    publishClock(k, 3);
    crashAt(k, 3);
    if (utility_alive && !await(k, 3, {kUtility}, lockstep::Completion::kStepDoneAndSample, s.runtime.plan_deadline_s)) break;
    phase_s[3] += duration<double>(steady_clock::now() - tp).count();
    if (rec.plan) {
      const auto& p = *rec.plan;
      policy = p.policy();
      plan_solve_s.push_back(p.solve_s());
      plan_gap.push_back(p.gap());
      plan_repairs += p.repairs();
      plan_fallbacks += p.fallback() ? 1 : 0;
      std::vector<std::string> closes;
      for (const auto& c : p.switches()) {
        if (c.close()) closes.push_back(c.name());
        else rec.refusals.push_back({c.name(), "opening a switch is not part of black start"});
      }
      // In order; a close that joins two live islands waits for the synchronizer,
      // which acts inside the interval once the new set points have settled (step 5).
      for (const auto& name : closes) {
        if (topology.joinsTwoIslands(topology.switchIndex(name))) {
          sync_closes.push_back(name);
          continue;
        }
        for (const auto& r : topology.closeSwitches({name}, sync_check)) rec.refusals.push_back({r.subject, r.reason});
      }
      std::vector<int> pickups;
      for (int id : p.served_houses()) {
        if (absent.count(id)) rec.refusals.push_back({"house " + std::to_string(id), "house absent"});
        else pickups.push_back(id);
      }
      for (const auto& r : topology.pickUp(pickups)) rec.refusals.push_back({r.subject, r.reason});
      std::fill(planned_p_kw.begin(), planned_p_kw.end(), std::nan(""));
      std::fill(stated_mismatch_kw.begin(), stated_mismatch_kw.end(), std::nan(""));
      for (const auto& sp : p.gfms())
        for (size_t i = 0; i < s.gfms.size(); ++i) {
          if (s.gfms[i].name != sp.name()) continue;
          if (std::isfinite(sp.f_shift_hz())) f_shift[i] = sp.f_shift_hz();
          if (p.policy() == "mpc") planned_p_kw[i] = sp.p_kw();
          if (sp.mismatch_kw() >= 0) stated_mismatch_kw[i] = sp.mismatch_kw();
        }
      for (const auto& pv : p.pvs())
        for (size_t i = 0; i < s.pvs.size(); ++i)
          if (s.pvs[i].name == pv.name() && std::isfinite(pv.p_max_kw()) && pv.p_max_kw() >= 0) pv_cap_kw[i] = pv.p_max_kw();
    } else {
      log_->warn("step {}: no ControlPlan; keeping the present state", k);
    }
    for (const auto& [subject, reason] : rec.refusals) log_->warn("step {}: refused {}: {}", k, subject, reason);
    summary.refused(static_cast<int>(rec.refusals.size()));

    // 4. Operation. A house's MeterStatus (energized or not during this step) is its
    // go-ahead; the phase-4 clock goes to the utility only (ClockPartitions.h).
    tp = steady_clock::now();
    for (const auto& h : s.houses) {
      MeterStatus ms;
      ms.house_id(h.id);
      ms.step(k);
      ms.energized(topology.houseServed(h.id));
      ms.absent(absent.count(h.id) > 0);
      // The smart meter's voltage from the last AC solution (1.0 before its bus has one).
      ms.voltage_pu(ms.energized() ? physics.voltagePu(h.bus, h.phases.empty() ? 1 : h.phases.front()).value_or(1.0) : 0.0);
      status_out.write(ms);
      rec.status[h.id] = ms;
    }

    publishClock(k, 4);
    crashAt(k, 4);
    if (!await(k, 4, liveHouses(), lockstep::Completion::kSample, s.runtime.phase_deadline_s)) break;
    phase_s[4] += duration<double>(steady_clock::now() - tp).count();

    // 5. What happens during the step.
    std::map<int, std::pair<double, double>> meter;
    for (const auto& [id, m] : rec.meter)
      if (!absent.count(id)) {
        meter[id] = {m.p_kw(), m.q_kvar()};
        last_p_kw[id] = m.p_kw();
      }
    for (int id : absent)
      summary.absentStep(id, topology.houseServed(id), std::max(0.0, last_p_kw[id]) * s.dt_s / 3600.0);
    std::vector<double> pv_kw;
    for (size_t i = 0; i < s.pvs.size(); ++i)
      pv_kw.push_back(std::min(pv_cap_kw[i], scenario::pvAvailableKw(s.pvs[i], profiles.ghiWm2(t_k))));
    const auto t_phys = steady_clock::now();
    // The synchronizer closes each tie at its instant within the interval (or refuses).
    int sync_refused = 0;
    for (const auto& c : physics.synchronize(topology, sync_closes, meter, pv_kw, f_shift, s.dt_s)) {
      if (c.closed) {
        log_->info("step {}: {}", k, c.reason);
        sync_closes_done.push_back({{"switch", c.switch_name}, {"step", k}, {"time", formatClock(t_k)},
                                    {"after_s", c.t_close_s}, {"angle_deg", c.angle_deg}, {"slip_hz", c.slip_hz},
                                    {"bias_hz", c.bias_hz}});
        continue;
      }
      rec.refusals.push_back({c.switch_name, c.reason});
      log_->warn("step {}: refused {}: {}", k, c.switch_name, c.reason);
      ++sync_refused;
    }
    summary.refused(sync_refused);
    std::vector<double> planned_dp_kw(s.gfms.size(), std::nan(""));
    for (size_t i = 0; i < s.gfms.size(); ++i)
      planned_dp_kw[i] = planned_p_kw[i] - (i < physics.last().gfms.size() ? physics.last().gfms[i].p_kw : 0.0);
    const auto& ph = physics.advance(topology, meter, pv_kw, f_shift, s.dt_s);
    physics_s += duration<double>(steady_clock::now() - t_phys).count();
    if (!ph.ac_converged) log_->error("step {}: {}", k, ph.ac_message);
    for (const auto& note : ph.notes) log_->warn("step {}: {}", k, note);
    for (const auto& gp : ph.gfms)
      if (gp.over_rating) log_->warn("step {}: {}", k, gp.rating_reason);
    phys_sum.add(k, t_k, ph);
    phys_sum.addMismatch(ph, planned_dp_kw, stated_mismatch_kw);
    for (size_t i = 0; i < ph.gfms.size(); ++i) {
      const auto& gp = ph.gfms[i];
      freq_csv << k << formatClock(t_k) << gp.name << gp.island << gp.tg_tied << gp.dp_kw << gp.shift_step_hz << gp.sim_nadir_hz
               << gp.pred_nadir_hz << gp.sim_rocof_hz_s << gp.pred_rocof_hz_s << gp.sim_qss_hz << gp.pred_qss_hz
               << planned_dp_kw[i] << stated_mismatch_kw[i];
      freq_csv.endRow();
    }
    freq_csv.flush();
    // Restored load: energy the grid delivered to served houses (a house exporting
    // receives none); the signed net energy is kept beside it.
    double served_kwh = 0, net_kwh = 0;
    const auto served = topology.servedHouses();
    for (int id : served)
      if (meter.count(id)) {
        served_kwh += std::max(0.0, meter[id].first) * s.dt_s / 3600.0;
        net_kwh += meter[id].first * s.dt_s / 3600.0;
      }
    net_served_kwh += net_kwh;
    std::vector<bool> blocks(s.blocks.size()), switches(s.switches.size());
    for (size_t b = 0; b < blocks.size(); ++b) blocks[b] = topology.blockEnergized(static_cast<int>(b));
    for (size_t i = 0; i < switches.size(); ++i) switches[i] = topology.switchClosed(static_cast<int>(i));
    summary.step(k, blocks, switches, topology.tgConnected(), static_cast<int>(served.size()), served_kwh);
    if (const int n = secondUtilitySamples(); n > second_utility_seen) {
      log_->warn("step {}: {} samples from a second utility refused (participant {}): one utility at a time", k,
                 n - second_utility_seen, lastRefusedUtility());
      second_utility_seen = n;
    }
    if (const int n = foreignSamples(); n > foreign_seen) {
      log_->warn("step {}: {} samples dropped: they came on one house's topic under another house's id", k, n - foreign_seen);
      foreign_seen = n;
    }
    // A GFM whose battery reached its floor trips at the end of the interval: its island
    // goes dark from the next step unless another source feeds it.
    for (int gi = 0; gi < static_cast<int>(s.gfms.size()); ++gi) {
      const double floor_kwh = s.gfms[gi].soc_min * s.gfms[gi].e_max_kwh;
      if (topology.gfmTripped(gi) || physics.energyKwh(gi) > floor_kwh + 1e-9) continue;
      topology.tripGfm(gi);
      log_->warn("step {} {}: GFM {} tripped: its battery is at {:.3f} kWh, its floor {:.3f} kWh (soc_min {})", k,
                 formatClock(t_k), s.gfms[gi].name, physics.energyKwh(gi), floor_kwh, s.gfms[gi].soc_min);
      gfm_trips.push_back({{"gfm", s.gfms[gi].name}, {"step", k}, {"time", formatClock(t_k + s.dt_s)}});
    }

    // The recorder waits (briefly) for the ranges and dispatches of this step, which
    // travel between the other nodes, so that the files do not depend on timing.
    const auto rec_deadline = steady_clock::now() + seconds(5);
    while (steady_clock::now() < rec_deadline && !stop.load()) {
      bell.reset();
      pump();
      size_t expected_ranges = 0;
      for (const auto& h : s.houses) expected_ranges += absent.count(h.id) ? 0 : 1;
      if (rec.ranges.size() >= expected_ranges && (!utility_alive || rec.dispatch.size() >= s.houses.size())) break;
      bell.waitFor(1, steady_clock::now() + milliseconds(20));
    }
    recorder.record(rec);
    recorder.recordHouses(rec, gei_houses, served);
    // The step in aggregate, for viewers (they read no house topic).
    {
      GridEvents ev;
      ev.step(k);
      ev.sim_time_s(t_k);
      ev.houses_served(static_cast<int32_t>(served.size()));
      ev.gei_houses_served(static_cast<int32_t>(
          std::count_if(served.begin(), served.end(), [&](int id) { return std::find(gei_houses.begin(), gei_houses.end(), id) != gei_houses.end(); })));
      restored_so_far_kwh += served_kwh;
      refused_so_far += static_cast<int>(rec.refusals.size());
      ev.restored_kwh(restored_so_far_kwh);
      ev.refused_commands(refused_so_far);
      ev.absent_houses(std::vector<int32_t>(absent.begin(), absent.end()));
      std::vector<std::string> what;
      for (size_t i = 0; i < switches.size(); ++i)
        if (switches[i] && !switches_before[i]) what.push_back("switch " + s.switches[i].name + " closed");
      for (const auto& c : sync_closes_done) {
        if (c["step"] != k) continue;
        const int i = topology.switchIndex(c["switch"].get<std::string>());
        const bool to_tg = i >= 0 && (s.switches[i].block_a == s.tg.block || s.switches[i].block_b == s.tg.block);
        what.push_back("SSW " + c["switch"].get<std::string>() + " synchronized " +
                       fmt::format("{:.1f}", c["after_s"].get<double>()) + " s into the step: " +
                       (to_tg ? "tied to the transmission grid" : "islands merged"));
      }
      if (topology.tgConnected() && !tg_before) what.push_back("feeder resynchronized with the transmission grid");
      for (const auto& [subject, reason] : rec.refusals) what.push_back("refused " + subject + ": " + reason);
      for (int id : absent)
        if (!absent_before.count(id)) what.push_back("house " + std::to_string(id) + " absent");
      for (const auto& t : gfm_trips)
        if (t["step"] == k) what.push_back("GFM " + t["gfm"].get<std::string>() + " tripped at its energy floor");
      for (auto& w : what) {
        if (ev.events().size() >= 64) break;
        ev.events().push_back(w.substr(0, 200).c_str());
      }
      events_out.write(ev);
      recorder.recordEvents(ev);
      switches_before = switches;
      tg_before = topology.tgConnected();
      absent_before = absent;
    }
    log_->info("step {}/{} {}: {} blocks energized, {} houses served, {:.1f} kWh", k + 1, s.steps(),
               formatClock(t_k), std::count(blocks.begin(), blocks.end(), true), served.size(), served_kwh);
    records.erase(k);
    steps_wall_s += duration<double>(steady_clock::now() - t_step).count();
    st.completed_step = k;
    try {
      saveCheckpoint(state_path, {st, topology.state(), physics.state(), summary.state()});
    } catch (const InputError& e) {
      log_->error("step {}: the checkpoint was not saved ({})", k, e.what());
    }
    if (s.runtime.pacing_s > 0) {
      const auto until = tp + duration_cast<steady_clock::duration>(duration<double>(s.runtime.pacing_s));
      while (steady_clock::now() < until && !stop.load()) std::this_thread::sleep_for(milliseconds(50));
    }
  }
  if (stop.load()) {
    log_->warn("interrupted; results so far are in {}", options_.out_dir);
    return kExitInterrupted;
  }
  publishClock(s.steps(), 0);
  summary.extra()["controller"] = policy;
  summary.extra()["gfm_trips"] = gfm_trips;
  summary.extra()["synchronized_closes"] = sync_closes_done;
  summary.extra()["foreign_key_samples"] = foreignSamples();
  summary.extra()["second_utility_samples"] = secondUtilitySamples();
  if (policy == "mpc" && !plan_solve_s.empty()) {
    // Solver wall time is not reproducible run to run; it sits with the MPC's figures.
    auto sorted = plan_solve_s;
    std::sort(sorted.begin(), sorted.end());
    const size_t n = sorted.size();
    const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    summary.extra()["mpc"] = {{"solves", n},
                              {"median_s", median},
                              {"max_s", sorted.back()},
                              {"max_gap", *std::max_element(plan_gap.begin(), plan_gap.end())},
                              {"repairs", plan_repairs},
                              {"fallbacks", plan_fallbacks}};
  }
  {
    auto& x = summary.extra();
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
    x["limits"] = {{"rocof_hz_per_s", s.limits.rocof_hz_per_s},
                   {"frequency_min_hz", s.limits.frequency_min_hz},
                   {"frequency_max_hz", s.limits.frequency_max_hz},
                   {"nadir_max_deviation_hz", s.limits.nadir_max_deviation_hz},
                   {"qss_max_deviation_hz", s.limits.qss_max_deviation_hz},
                   {"voltage_min_pu", s.limits.voltage_min_pu},
                   {"voltage_max_pu", s.limits.voltage_max_pu}};
    nlohmann::json blocks = nlohmann::json::object(), types = nlohmann::json::object();
    for (const auto& w : s.switches) {
      blocks[w.name] = {s.blocks[w.block_a].name, s.blocks[w.block_b].name};
      types[w.name] = w.type == scenario::SwitchType::kSsw ? "SSW" : "ESW";
    }
    x["switch_blocks"] = blocks;
    x["switch_types"] = types;
    x["islands_merged_at"] = phys_sum.merged_at ? nlohmann::json(formatClock(*phys_sum.merged_at)) : nlohmann::json(nullptr);
  }
  summary.extra()["net_served_energy_kwh"] = std::round(net_served_kwh * 1000.0) / 1000.0;
  // Wall-clock figures (not reproducible run to run) are kept together under "timing".
  summary.extra()["timing"] = {{"startup_s", startup_s},
                               {"phase_wall_s", {{"ranges", phase_s[2]}, {"plan", phase_s[3]}, {"operation", phase_s[4]}}},
                               {"physics_s", physics_s},
                               {"steps_wall_s", steps_wall_s},
                               {"physics_per_step_s", s.steps() > 0 ? physics_s / s.steps() : 0.0}};
  const std::string out = options_.out_dir.empty() ? "results" : options_.out_dir;
  summary.write(out + "/summary.json", duration<double>(steady_clock::now() - wall_start).count());
  log_->info("run finished; summary in {}/summary.json", out);
  // Give reliable delivery of the final clock a moment before the participant goes.
  std::this_thread::sleep_for(milliseconds(500));
  return kExitOk;
}

}  // namespace gei::gridsim
