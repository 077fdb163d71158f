#include "utility_controller/app/ControllerApp.h"

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <optional>
#include <set>
#include <thread>

#include <unistd.h>

#include "common/core/Error.h"
#include "common/core/ExitCode.h"
#include "common/dds/ClockPartitions.h"
#include "common/dds/DispatchLog.h"
#include "common/dds/Endpoints.h"
#include "common/dds/SampleQueue.h"
#include "common/dds/StepDoneWriter.h"
#include "common/runtime/Node.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace gei::controller {

using namespace std::chrono;
using namespace gei::msg;

std::string checkRange(const scenario::Scenario& s, int house_id, const std::vector<double>& lower,
                       const std::vector<double>& upper) {
  if (s.house(house_id) == nullptr) return "unknown house id " + std::to_string(house_id);
  const auto n = static_cast<size_t>(s.horizon);
  if (lower.size() != n || upper.size() != n)
    return "wrong horizon length " + std::to_string(lower.size()) + "/" + std::to_string(upper.size()) +
           " (expected " + std::to_string(n) + ")";
  for (size_t j = 0; j < n; ++j) {
    if (!std::isfinite(lower[j]) || !std::isfinite(upper[j]))
      return "non-finite value at interval " + std::to_string(j + 1);
    if (lower[j] > upper[j] + 1e-6) return "lower above upper at interval " + std::to_string(j + 1);
  }
  return {};
}

namespace {

// A resumed utility joins once the dead one's participant lease (10 s) has run out.
constexpr double kResumeWaitS = 12;

state::GridSnapshot toSnapshot(const scenario::Scenario& s, const GridState& g) {
  state::GridSnapshot out;
  out.step = g.step();
  out.time_s = g.sim_time_s();
  out.tg_available = g.tg_available();
  out.tg_connected = g.tg_connected();
  out.switch_closed.assign(s.switches.size(), false);
  for (const auto& w : g.switches())
    for (size_t i = 0; i < s.switches.size(); ++i)
      if (s.switches[i].name == w.name()) out.switch_closed[i] = w.closed();
  out.block_energized.assign(s.blocks.size(), false);
  out.block_island.assign(s.blocks.size(), -1);
  for (const auto& b : g.blocks()) {
    const int i = s.blockIndex(b.name());
    if (i < 0) continue;
    out.block_energized[i] = b.energized();
    out.block_island[i] = b.island();
  }
  out.gfms.resize(s.gfms.size());
  for (size_t i = 0; i < s.gfms.size(); ++i) out.gfms[i].name = s.gfms[i].name;
  for (const auto& m : g.gfms())
    for (size_t i = 0; i < s.gfms.size(); ++i)
      if (s.gfms[i].name == m.name())
        out.gfms[i] = {m.name(), m.p_kw(),        m.q_kvar(),   m.f_hz(),    m.soc(),
                       m.energy_kwh(), m.rocof_hz_s(), m.nadir_hz(), m.tripped(), m.loss_kw()};
  out.served_houses.assign(g.served_houses().begin(), g.served_houses().end());
  return out;
}

}  // namespace

ControllerApp::ControllerApp(const runtime::NodeOptions& options, scenario::Scenario scenario,
                             std::string policy_name, Policy policy, PvForecaster pv_forecast,
                             std::shared_ptr<spdlog::logger> log, PolicyState policy_state, ControllerFaults faults)
    : options_(options), scenario_(std::move(scenario)), policy_name_(std::move(policy_name)),
      policy_(std::move(policy)), pv_forecast_(std::move(pv_forecast)), log_(std::move(log)),
      policy_state_(std::move(policy_state)), faults_(faults) {}

void ControllerApp::crash(int step, const char* when) const {
  log_->warn("step {}: --crash-at: killing itself {}", step, when);
  log_->flush();
  std::raise(SIGKILL);
  std::abort();
}

int ControllerApp::run(const std::atomic<bool>& stop) {
  const std::string me = "utility";
  if (faults_.resume) {
    // As a resumed grid_sim: joining while the dead utility's participant (same name, its
    // 10 s lease, data/dds/gei_qos.xml) is still known left two houses' range writers
    // unmatched for the rest of a default run; they went unserved and their load drop was
    // not in the plan (RoCoF 2.08 Hz/s at 11:30).
    log_->info("resuming: waiting {:.0f} s for the previous utility's lease to run out", kResumeWaitS);
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(kResumeWaitS * 1000));
    while (std::chrono::steady_clock::now() < until && !stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (stop.load()) return kExitInterrupted;
  }
  const dds::ParticipantOptions mine{options_.domain_id, me, options_.qos_file};
  dds::Participant participant(mine);
  // The houses' topics: on this participant, or on one per group of houses (HouseParticipants.h).
  dds::HouseParticipants houses(participant, mine, scenario_.houseIds());
  log_->info("DDS: {}; the houses' topics on {} participant(s)", participant.description(), houses.all().size());
  // Samples are queued on the receive thread. This thread wakes for the clock and the
  // GridState (`bell`); the 85 ranges of a step wait quietly (`ranges_bell` is never waited
  // on): they were all written before grid_sim ends phase 2, and woke it 30 times a step.
  dds::Doorbell bell, ranges_bell;
  dds::QueuedReader<dds::Reader<SimClockPubSubType>> clock_in(bell, participant, "SimClock",
                                                              dds::EndpointOptions::inPartition(dds::kUtilityClockPartition));
  dds::QueuedReader<dds::Reader<GridStatePubSubType>> grid_in(bell, participant, "GridState");
  dds::QueuedReader<dds::AllHousesReader<FlexibilityRangePubSubType>> range_in(ranges_bell, houses.ofHouse(), "FlexibilityRange",
                                                                              scenario_.houseIds());
  dds::Writer<ControlPlanPubSubType> plan_out(participant, "ControlPlan");
  dds::HouseWriter<DispatchSignalPubSubType> dispatch_out(houses.ofHouse(), "DispatchSignal", scenario_.houseIds());
  dds::Writer<DispatchLogPubSubType> dispatch_log_out(participant, "DispatchLog");  // the recorder's copy
  dds::StepDoneWriter done_out(participant, me);

  // The checkpoint after each plan: the step and the policy's state. A restart goes on
  // from it when the run (grid_sim's run id) is the one that wrote it.
  const std::string state_path = options_.out_dir.empty() ? "" : options_.out_dir + "/utility.state";
  std::optional<io::CheckpointReader> found;
  std::string start_note;
  if (!state_path.empty() && std::filesystem::exists(state_path)) {
    try {
      found = io::CheckpointReader::load(state_path);
      start_note = "; checkpoint after step " + std::to_string(found->integer("utility.step"));
    } catch (const InputError& e) {
      found.reset();
      log_->error("{}; starting without it", e.what());
      start_note = "; checkpoint unreadable: starting new";
    }
  }
  // The pid makes each process's "ready" its own: a resumed grid_sim tells a restart from history.
  done_out.write(-1, 0, true, policy_name_ + "; pid " + std::to_string(::getpid()) + start_note);

  std::map<int, GridState> grid_by_step;
  std::map<int, std::map<int, state::FlexRange>> ranges_by_step;
  std::optional<SimClock> clock;
  int planned = -1;
  bool clock_seen = false;
  std::uint64_t run_id = 0;
  std::optional<steady_clock::time_point> gone_since;  // grid_sim's clock writer lost since
  std::optional<ControlPlan> last_plan;  // the last plan sent, with its dispatches
  std::vector<DispatchSignal> last_dispatch;
  steady_clock::time_point last_sent{};
  const auto started = steady_clock::now();
  // When phase 3 of the pending step began (meaningful while planning_started).
  bool planning_started = false;
  steady_clock::time_point phase3_since{};
  // Ranges were written before the houses acknowledged phase 2; wait only for transport.
  const auto range_wait = duration<double>(std::min(10.0, scenario_.runtime.phase_deadline_s / 2));

  while (!stop.load()) {
    // While phase 3 waits for its inputs, they are looked for every 5 ms.
    bell.waitFor(1, steady_clock::now() + milliseconds(planning_started ? 5 : 100));
    bell.reset();
    for (auto& g : grid_in.takeAll()) grid_by_step[g.step()] = g;
    for (auto& r : range_in.takeAll()) {
      const auto why = checkRange(scenario_, r.house_id(), r.lower_kw(), r.upper_kw());
      if (!why.empty()) {
        log_->warn("step {}: FlexibilityRange from house {} rejected: {}", r.step(), r.house_id(), why);
        continue;
      }
      ranges_by_step[r.step()][r.house_id()] = {r.lower_kw(), r.upper_kw(), r.fallback()};
    }
    for (auto& c : clock_in.takeAll()) {
      if (c.step() == faults_.crash_step && c.phase() == faults_.crash_phase && faults_.crash_phase != 3)
        crash(c.step(), c.phase() == 2 ? "on the ranges clock" : "on the operation clock");
      clock = c;
    }
    if (!clock) {
      if (steady_clock::now() - started > duration<double>(scenario_.runtime.startup_deadline_s * 2)) {
        log_->error("no SimClock from grid_sim; giving up");
        return kExitRuntimeError;
      }
      continue;
    }
    if (!clock_seen) {
      clock_seen = true;
      run_id = clock->run_id();
      if (found) {
        try {
          if (found->text("utility.run_id") != std::to_string(run_id))
            throw InputError(state_path + " belongs to another run (run id " + found->text("utility.run_id") + ")");
          policy_state_.restore(*found);
          planned = static_cast<int>(found->integer("utility.step"));
          log_->info("resumed from {} after step {}", state_path, planned);
        } catch (const InputError& e) {
          log_->warn("{}; starting new", e.what());
        }
      }
    }
    if (clock->phase() == 0) {
      if (const int n = range_in.reader().foreignSamples(); n > 0)
        log_->warn("{} ranges came on one house's topic under another house's id and were dropped", n);
      log_->info("run finished");
      // Silently: the utility's goodbye to grid_sim's participants can abort grid_sim.
      runtime::exitFinishedRun(*log_, kExitOk);
    }
    if (clock_in.reader().matched() == 0) {
      // A cut link or a restart: wait for the clock to come back, up to the grace.
      if (!gone_since) {
        gone_since = steady_clock::now();
        log_->warn("grid_sim is gone (SimClock writer lost); waiting up to {:.0f} s (runtime.restart_grace_s) for it",
                   scenario_.runtime.restart_grace_s);
      } else if (steady_clock::now() - *gone_since > duration<double>(scenario_.runtime.restart_grace_s)) {
        log_->error("grid_sim has been gone for {:.0f} s (runtime.restart_grace_s); stopping",
                    scenario_.runtime.restart_grace_s);
        return kExitRuntimeError;
      }
      continue;
    }
    if (gone_since) log_->info("grid_sim's clock is back");
    gone_since.reset();
    const int k = clock->step();
    // A plan grid_sim has not taken yet (the clock is still at its phase 3) is sent again:
    // it refuses a restarted utility's samples until the dead one's lease has run out.
    if (clock->phase() == 3 && planned == k && last_plan && steady_clock::now() - last_sent > seconds(2)) {
      log_->info("step {}: the plan is not taken yet; sending it again", k);
      plan_out.write(*last_plan);
      for (const auto& d : last_dispatch) dispatch_out.write(d);
      for (const auto& chunk : dds::packDispatchLog(k, last_dispatch)) dispatch_log_out.write(chunk);
      last_sent = steady_clock::now();
    }
    if (clock->phase() != 3 || planned >= k) continue;
    if (k == faults_.crash_step && faults_.crash_phase == 3) crash(k, "before planning");
    if (!planning_started) {
      planning_started = true;
      phase3_since = steady_clock::now();
    }

    // Wait for this step's GridState and the ranges of every house not declared absent.
    std::set<int> absent(clock->absent_houses().begin(), clock->absent_houses().end());
    auto& ranges = ranges_by_step[k];
    std::vector<int> missing;
    for (const auto& h : scenario_.houses)
      if (!absent.count(h.id) && !ranges.count(h.id)) missing.push_back(h.id);
    const bool have_grid = grid_by_step.count(k) > 0;
    const bool waited_out = steady_clock::now() - phase3_since > range_wait;
    if ((!missing.empty() || !have_grid) && !waited_out) continue;
    if (!missing.empty()) {
      std::string list;
      for (int id : missing) list += " " + std::to_string(id);
      log_->warn("step {}: no valid range from houses{}; those not served now are not picked up", k, list);
    }
    if (!have_grid) {
      log_->error("step {}: no GridState; publishing no plan", k);
      done_out.write(k, 3, false, "no GridState");
      planned = k;
      planning_started = false;
      continue;
    }

    const auto snapshot = toSnapshot(scenario_, grid_by_step[k]);
    const auto t0 = steady_clock::now();
    const double inputs_ms = duration<double, std::milli>(t0 - phase3_since).count();
    state::PlanDecision plan;
    try {
      plan = policy_(snapshot, ranges, pv_forecast_(snapshot.time_s));
    } catch (const InputError& e) {
      // A state the planner cannot take (it says what) costs this step's plan, not the
      // run: grid_sim holds the feeder while no plan comes, and the next state may do.
      log_->error("step {}: no plan for this grid state ({}); publishing no plan", k, e.what());
      done_out.write(k, 3, false, "grid state not plannable");
      planned = k;
      planning_started = false;
      continue;
    }
    plan.solve_s = duration<double>(steady_clock::now() - t0).count();

    ControlPlan out;
    out.step(k);
    out.policy(policy_name_);
    out.fallback(plan.fallback);
    for (const auto& sw : plan.close_switches) {
      SwitchCommand c;
      c.name(sw);
      c.close(true);
      out.switches().push_back(c);
    }
    for (const auto& g : plan.gfms) {
      GfmSetpoint sp;
      sp.name(g.name);
      sp.v_ref_pu(g.v_ref_pu);
      sp.f_shift_hz(g.f_shift_hz);
      sp.p_kw(g.p_kw);
      sp.mismatch_kw(g.mismatch_kw);
      out.gfms().push_back(sp);
    }
    for (const auto& [name, kw] : plan.pv_max_kw) {
      PvSetpoint p;
      p.name(name);
      p.p_max_kw(kw);
      out.pvs().push_back(p);
    }
    out.served_houses(std::vector<int32_t>(plan.served_houses.begin(), plan.served_houses.end()));
    out.solve_s(plan.solve_s);
    out.gap(plan.gap);
    out.objective(plan.objective);
    out.repairs(plan.repairs);
    const bool ok = plan_out.write(out);
    last_plan = out;
    last_dispatch.clear();
    last_sent = steady_clock::now();
    for (const auto& h : scenario_.houses) {
      DispatchSignal d;
      d.house_id(h.id);
      d.step(k);
      auto it = plan.dispatch_kw.find(h.id);
      const bool served = std::binary_search(plan.served_houses.begin(), plan.served_houses.end(), h.id);
      d.served(served && it != plan.dispatch_kw.end());
      d.p_ref_kw(d.served() ? it->second : std::vector<double>(scenario_.horizon, 0.0));
      dispatch_out.write(d);
      last_dispatch.push_back(d);
    }
    for (const auto& chunk : dds::packDispatchLog(k, last_dispatch)) dispatch_log_out.write(chunk);
    log_->info("step {} {}: {} switch commands, {} houses served, solve {:.3f} s, inputs after {:.0f} ms, "
               "published after {:.0f} ms{}",
               k, formatClock(snapshot.time_s), plan.close_switches.size(), plan.served_houses.size(), plan.solve_s,
               inputs_ms, duration<double, std::milli>(steady_clock::now() - phase3_since).count(),
               plan.fallback ? " (FALLBACK plan)" : "");
    done_out.write(k, 3, ok, plan.fallback ? "fallback plan" : "");
    planned = k;
    if (!state_path.empty()) {
      io::CheckpointWriter w;
      w.put("utility.run_id", std::to_string(run_id));
      w.put("utility.step", k);
      policy_state_.save(w);
      try {
        w.save(state_path);
      } catch (const InputError& e) {
        log_->error("step {}: the checkpoint was not saved ({})", k, e.what());
      }
    }
    planning_started = false;
    grid_by_step.erase(grid_by_step.begin(), grid_by_step.upper_bound(k));
    ranges_by_step.erase(ranges_by_step.begin(), ranges_by_step.upper_bound(k));
  }
  return kExitInterrupted;
}

}  // namespace gei::controller
