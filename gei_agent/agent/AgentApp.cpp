#include "gei_agent/agent/AgentApp.h"

#include <filesystem>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>

#include "common/core/ExitCode.h"
#include "common/dds/ClockPartitions.h"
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

namespace {
// One house's side of the lockstep, fed with samples as they arrive (on Fast DDS's receive
// thread) and with the time (on the main thread); the caller serializes the calls.
class HouseLoop {
 public:
  HouseLoop(const scenario::Scenario& s, int house_id, HouseBehaviour& house, spdlog::logger& log,
            dds::Writer<FlexibilityRangePubSubType>& range_out, dds::Writer<MeterReadingPubSubType>& meter_out,
            dds::StepDoneWriter& done_out, std::string out_dir)
      : s_(s), house_id_(house_id), house_(house), log_(log), range_out_(range_out), meter_out_(meter_out),
        done_out_(done_out), out_dir_(std::move(out_dir)),
        // How long phase 4 waits for an energized house's DispatchSignal after its
        // MeterStatus: the utility wrote it before grid_sim wrote the status, so only
        // transport delay is waited for.
        sample_wait_(std::min(10.0, s.runtime.phase_deadline_s / 2)) {}

  // The run's exit code once it is decided.
  const std::optional<int>& result() const { return result_; }

  void onClocks(const std::vector<gei::msg::SimClock>& clocks) {
    for (const auto& c : clocks)
      if (!result_) onClock(c);
    tryOperate();
  }
  void onStatus(std::vector<gei::msg::MeterStatus> samples) {
    for (auto& m : samples) status_by_step_[m.step()] = std::move(m);
    tryOperate();
  }
  void onDispatch(std::vector<gei::msg::DispatchSignal> samples) {
    for (auto& d : samples) dispatch_by_step_[d.step()] = std::move(d);
    tryOperate();
  }
  // The clock's own checks: grid_sim never seen or gone, and phase 4's wait for samples.
  void onTimer(duration<double> since_start, bool grid_sim_gone) {
    if (result_) return;
    const auto startup_deadline = duration<double>(s_.runtime.startup_deadline_s * 2);
    if (!clock_seen_ && since_start > startup_deadline) {
      log_.error("no SimClock from grid_sim within {:.0f} s; giving up", startup_deadline.count());
      result_ = kExitRuntimeError;
    } else if (clock_seen_ && grid_sim_gone) {
      log_.error("grid_sim is gone (SimClock writer lost); stopping");
      result_ = kExitRuntimeError;
    } else {
      tryOperate();
    }
  }

 private:
  void onClock(const gei::msg::SimClock& clock) {
    clock_seen_ = true;
    const std::string me = "house_" + std::to_string(house_id_);
    if (clock.phase() == 0) {
      log_.info("run finished at step {}", clock.step());
      if (!out_dir_.empty()) {
        const std::string dir = out_dir_ + "/houses";
        house_.writePrivateLog(dir + "/" + me + ".csv");
        // Owner only, also where the folder was there before this process (main sets the umask).
        std::error_code ignored;
        std::filesystem::permissions(dir, std::filesystem::perms::owner_all, std::filesystem::perm_options::replace, ignored);
      }
      result_ = kExitOk;
      return;
    }
    const int k = clock.step();
    if (clock.phase() == 2 && ranges_done_ < k) {
      const auto range = house_.estimateRange(clock.sim_time_s(), clock.dt_s(), s_.horizon);
      gei::msg::FlexibilityRange r;
      r.house_id(house_id_);
      r.step(k);
      r.lower_kw(range.lower_kw);
      r.upper_kw(range.upper_kw);
      r.fallback(range.fallback);
      // The range stands for this phase's StepDone; one is sent only with something to
      // report, before the range so that it is in hand when the range completes the barrier.
      if (range.fallback) done_out_.write(k, 2, true, "range fallback");
      if (!range_out_.write(r)) {
        log_.error("step {}: FlexibilityRange rejected by the middleware", k);
        done_out_.write(k, 2, false, "FlexibilityRange rejected by the middleware");
      }
      ranges_done_ = k;
    }
  }

  // Phase 4 of step k begins for this house with its MeterStatus for k (grid_sim writes it
  // once the plan is applied; the houses do not hear the phase-4 clock, ClockPartitions.h):
  // operate then, once the DispatchSignal is in hand too if energized, or after a short wait.
  void tryOperate() {
    if (result_) return;
    if (pending_step_ < 0) {
      const auto next = status_by_step_.upper_bound(operated_);
      if (next == status_by_step_.end()) return;
      pending_step_ = next->first;
      pending_since_ = steady_clock::now();
    }
    const int k = pending_step_;
    const auto& st = status_by_step_.at(k);
    auto dp = dispatch_by_step_.find(k);
    const bool waited_out = steady_clock::now() - pending_since_ > sample_wait_;
    const bool energized = st.energized();
    if (energized && dp == dispatch_by_step_.end() && !waited_out) return;
    std::string note;
    const std::vector<double>* dispatch = nullptr;
    if (energized && dp != dispatch_by_step_.end() && dp->second.served()) {
      const auto why = checkDispatch(dp->second.p_ref_kw(), s_.horizon);
      if (why.empty()) {
        dispatch = &dp->second.p_ref_kw();
      } else {
        note = "dispatch rejected: " + why;
        log_.warn("step {}: {}", k, note);
      }
    }
    auto meter = house_.operate(s_.stepTime(k), s_.dt_s, energized, dispatch);
    if (!meter.note.empty()) note += (note.empty() ? "" : "; ") + meter.note;
    gei::msg::MeterReading m;
    m.house_id(house_id_);
    m.step(k);
    m.p_kw(meter.p_kw);
    m.q_kvar(meter.q_kvar);
    // As in phase 2: the reading stands for the StepDone, sent (first) only with a note.
    if (!note.empty()) done_out_.write(k, 4, true, note);
    if (!meter_out_.write(m)) {
      log_.error("step {}: MeterReading rejected by the middleware", k);
      done_out_.write(k, 4, false, "MeterReading rejected by the middleware");
    }
    operated_ = k;
    pending_step_ = -1;
    status_by_step_.erase(status_by_step_.begin(), status_by_step_.upper_bound(k));
    dispatch_by_step_.erase(dispatch_by_step_.begin(), dispatch_by_step_.upper_bound(k));
  }

  const scenario::Scenario& s_;
  int house_id_;
  HouseBehaviour& house_;
  spdlog::logger& log_;
  dds::Writer<FlexibilityRangePubSubType>& range_out_;
  dds::Writer<MeterReadingPubSubType>& meter_out_;
  dds::StepDoneWriter& done_out_;
  std::string out_dir_;
  duration<double> sample_wait_;
  std::map<int, gei::msg::MeterStatus> status_by_step_;
  std::map<int, gei::msg::DispatchSignal> dispatch_by_step_;
  int ranges_done_ = -1, operated_ = -1;
  bool clock_seen_ = false;
  // The step whose operation (phase 4) is pending, or -1, and since when.
  int pending_step_ = -1;
  steady_clock::time_point pending_since_{};
  std::optional<int> result_;
};
}  // namespace

int AgentApp::run(const std::atomic<bool>& stop) {
  // The samples drive the house from Fast DDS's receive thread (Reader::onSamples); this
  // thread only watches the time. `mutex` serializes the two and outlives the readers.
  std::mutex mutex;
  std::condition_variable finished;
  bool closed = false;

  const std::string me = "house_" + std::to_string(house_id_);
  dds::Participant participant({options_.domain_id, me, options_.qos_file});
  dds::Reader<SimClockPubSubType> clock_in(participant, "SimClock", dds::EndpointOptions::inPartition(dds::kHouseClockPartition));
  dds::HouseReader<MeterStatusPubSubType> status_in(participant, "MeterStatus", house_id_);
  dds::HouseReader<DispatchSignalPubSubType> dispatch_in(participant, "DispatchSignal", house_id_);
  // Everything a house writes goes on its own topics, so that a permission names them.
  dds::Writer<FlexibilityRangePubSubType> range_out(participant, dds::houseTopic("FlexibilityRange", house_id_),
                                                    dds::EndpointOptions::profileOf("FlexibilityRange"));
  dds::Writer<MeterReadingPubSubType> meter_out(participant, dds::houseTopic("MeterReading", house_id_),
                                                dds::EndpointOptions::profileOf("MeterReading"));
  dds::StepDoneWriter done_out(participant, me, dds::houseTopic("StepDone", house_id_));
  HouseLoop loop(scenario_, house_id_, *house_, *log_, range_out, meter_out, done_out, options_.out_dir);

  done_out.write(-1, 0, true, house_->hasGei() ? "gei" : "passive");

  // Runs `f` on the loop unless the run is over; wakes this thread when it decides the end.
  auto feed = [&](auto&& f) {
    std::lock_guard<std::mutex> lock(mutex);
    if (closed || loop.result()) return;
    f();
    if (loop.result()) finished.notify_all();
  };
  clock_in.onSamples([&](std::vector<gei::msg::SimClock> c) { feed([&] { loop.onClocks(c); }); });
  status_in.onSamples([&](std::vector<gei::msg::MeterStatus> m) { feed([&] { loop.onStatus(std::move(m)); }); });
  dispatch_in.onSamples([&](std::vector<gei::msg::DispatchSignal> d) { feed([&] { loop.onDispatch(std::move(d)); }); });

  const auto started = steady_clock::now();
  int rc = kExitInterrupted;
  while (!stop.load()) {
    {
      std::unique_lock<std::mutex> lock(mutex);
      finished.wait_for(lock, milliseconds(100), [&] { return loop.result().has_value(); });
      if (loop.result()) {
        rc = *loop.result();
        break;
      }
    }
    // Liveliness is read outside the mutex: the reader's lock is never taken under it.
    const bool gone = clock_in.aliveWriters() == 0 && clock_in.matched() == 0;
    feed([&] { loop.onTimer(steady_clock::now() - started, gone); });
  }
  if (const int n = status_in.foreignSamples() + dispatch_in.foreignSamples(); n > 0)
    log_->warn("{} samples on this house's topics carried another house's id and were dropped", n);
  std::lock_guard<std::mutex> lock(mutex);
  closed = true;  // callbacks still in flight return at once; the readers go next
  return rc;
}

}  // namespace gei::agent
