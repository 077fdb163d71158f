#include "gei_agent/agent/AgentApp.h"

#include <chrono>
#include <cmath>
#include <map>
#include <thread>

#include "common/core/ExitCode.h"
#include "common/dds/Endpoints.h"
#include "common/dds/StepDoneWriter.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace gei::agent {

using namespace std::chrono;
using gei::msg::DispatchSignalPubSubType;
using gei::msg::FlexibilityRangePubSubType;
using gei::msg::MeterReadingPubSubType;
using gei::msg::MeterStatusPubSubType;
using gei::msg::SimClockPubSubType;

std::string checkDispatch(const std::vector<double>& p, int horizon) {
  if (static_cast<int>(p.size()) != horizon)
    return "wrong length " + std::to_string(p.size()) + " (expected " + std::to_string(horizon) + ")";
  for (size_t j = 0; j < p.size(); ++j)
    if (!std::isfinite(p[j])) return "non-finite value at interval " + std::to_string(j + 1);
  return {};
}

AgentApp::AgentApp(const runtime::NodeOptions& options, scenario::Scenario scenario, int house_id,
                   std::unique_ptr<HouseBehaviour> house, std::shared_ptr<spdlog::logger> log)
    : options_(options), scenario_(std::move(scenario)), house_id_(house_id),
      house_(std::move(house)), log_(std::move(log)) {}

int AgentApp::run(const std::atomic<bool>& stop) {
  const std::string me = "house_" + std::to_string(house_id_);
  dds::Participant participant({options_.domain_id, me, options_.qos_file});
  dds::Reader<SimClockPubSubType> clock_in(participant, "SimClock");
  dds::HouseReader<MeterStatusPubSubType> status_in(participant, "MeterStatus", house_id_);
  dds::HouseReader<DispatchSignalPubSubType> dispatch_in(participant, "DispatchSignal", house_id_);
  dds::Writer<FlexibilityRangePubSubType> range_out(participant, "FlexibilityRange");
  dds::Writer<MeterReadingPubSubType> meter_out(participant, "MeterReading");
  dds::StepDoneWriter done_out(participant, me);

  done_out.write(-1, 0, true, house_->hasGei() ? "gei" : "passive");

  const int horizon = scenario_.horizon;
  std::map<int, gei::msg::MeterStatus> status_by_step;
  std::map<int, gei::msg::DispatchSignal> dispatch_by_step;
  int ranges_done = -1, operated = -1;
  bool clock_seen = false;
  const auto started = steady_clock::now();
  const auto startup_deadline = duration<double>(scenario_.runtime.startup_deadline_s * 2);
  // How long phase 4 waits for this step's MeterStatus/DispatchSignal after the clock:
  // they were written before the clock, so only transport delay is waited for.
  const auto sample_wait = duration<double>(std::min(10.0, scenario_.runtime.phase_deadline_s / 2));
  // The step whose operation (phase 4) is pending, or -1, and since when.
  int pending_step = -1;
  steady_clock::time_point pending_since{};

  while (!stop.load()) {
    participant.waitForData(milliseconds(100));
    for (auto& s : status_in.takeAll()) status_by_step[s.step()] = s;
    for (auto& d : dispatch_in.takeAll()) dispatch_by_step[d.step()] = d;
    std::optional<gei::msg::SimClock> clock;
    for (auto& c : clock_in.takeAll()) clock = c;

    if (!clock_seen && !clock) {
      if (steady_clock::now() - started > startup_deadline) {
        log_->error("no SimClock from grid_sim within {:.0f} s; giving up",
                    startup_deadline.count());
        return kExitRuntimeError;
      }
      continue;
    }
    if (clock) {
      clock_seen = true;
      if (clock->phase() == 0) {
        log_->info("run finished at step {}", clock->step());
        house_->writePrivateLog(options_.out_dir.empty() ? "" : options_.out_dir + "/houses/" + me + ".csv");
        return kExitOk;
      }
      const int k = clock->step();
      const SimSeconds t_k = clock->sim_time_s();
      if (clock->phase() == 2 && ranges_done < k) {
        const auto range = house_->estimateRange(t_k, clock->dt_s(), horizon);
        gei::msg::FlexibilityRange r;
        r.house_id(house_id_);
        r.step(k);
        r.lower_kw(range.lower_kw);
        r.upper_kw(range.upper_kw);
        r.fallback(range.fallback);
        // The range stands for this phase's StepDone; one is sent only with something to
        // report, before the range so that it is in hand when the range completes the barrier.
        if (range.fallback) done_out.write(k, 2, true, "range fallback");
        if (!range_out.write(r)) {
          log_->error("step {}: FlexibilityRange rejected by the middleware", k);
          done_out.write(k, 2, false, "FlexibilityRange rejected by the middleware");
        }
        ranges_done = k;
      }
      if (clock->phase() == 4 && operated < k && pending_step < 0) {
        pending_step = k;
        pending_since = steady_clock::now();
      }
    } else if (clock_in.aliveWriters() == 0 && clock_seen && clock_in.matched() == 0) {
      log_->error("grid_sim is gone (SimClock writer lost); stopping");
      return kExitRuntimeError;
    }

    // Phase 4 of step k: operate once this step's MeterStatus is in hand (and the
    // DispatchSignal, if energized), or after a short wait.
    if (pending_step >= 0) {
      const int k = pending_step;
      auto st = status_by_step.find(k);
      auto dp = dispatch_by_step.find(k);
      const bool waited_out = steady_clock::now() - pending_since > sample_wait;
      const bool energized = st != status_by_step.end() && st->second.energized();
      if (st == status_by_step.end() && !waited_out) continue;
      if (energized && dp == dispatch_by_step.end() && !waited_out) continue;
      std::string note;
      if (st == status_by_step.end()) note = "no MeterStatus for this step; operating unserved";
      const std::vector<double>* dispatch = nullptr;
      if (energized && dp != dispatch_by_step.end() && dp->second.served()) {
        const auto why = checkDispatch(dp->second.p_ref_kw(), horizon);
        if (why.empty()) {
          dispatch = &dp->second.p_ref_kw();
        } else {
          note = "dispatch rejected: " + why;
          log_->warn("step {}: {}", k, note);
        }
      }
      const SimSeconds t_k = scenario_.stepTime(k);
      auto meter = house_->operate(t_k, scenario_.dt_s, energized, dispatch);
      if (!meter.note.empty()) note += (note.empty() ? "" : "; ") + meter.note;
      gei::msg::MeterReading m;
      m.house_id(house_id_);
      m.step(k);
      m.p_kw(meter.p_kw);
      m.q_kvar(meter.q_kvar);
      // As in phase 2: the reading stands for the StepDone, sent (first) only with a note.
      if (!note.empty()) done_out.write(k, 4, true, note);
      if (!meter_out.write(m)) {
        log_->error("step {}: MeterReading rejected by the middleware", k);
        done_out.write(k, 4, false, "MeterReading rejected by the middleware");
      }
      operated = k;
      pending_step = -1;
      status_by_step.erase(status_by_step.begin(), status_by_step.upper_bound(k));
      dispatch_by_step.erase(dispatch_by_step.begin(), dispatch_by_step.upper_bound(k));
    }
  }
  return kExitInterrupted;
}

}  // namespace gei::agent
