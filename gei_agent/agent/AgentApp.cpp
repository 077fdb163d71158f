#include "gei_agent/agent/AgentApp.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>

#include <unistd.h>

#include "common/core/Error.h"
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
                   std::unique_ptr<HouseBehaviour> house, std::shared_ptr<spdlog::logger> log, AgentFaults faults)
    : options_(options), scenario_(std::move(scenario)), house_id_(house_id),
      house_(std::move(house)), log_(std::move(log)), faults_(faults) {}

namespace {
// One house's side of the lockstep, fed with samples as they arrive (on Fast DDS's receive
// thread) and with the time (on the main thread); the caller serializes the calls.
class HouseLoop {
 public:
  HouseLoop(const scenario::Scenario& s, int house_id, HouseBehaviour& house, spdlog::logger& log,
            dds::Writer<FlexibilityRangePubSubType>& range_out, dds::Writer<MeterReadingPubSubType>& meter_out,
            dds::StepDoneWriter& done_out, const std::string& out_dir, AgentFaults faults)
      : s_(s), house_id_(house_id), house_(house), log_(log), range_out_(range_out), meter_out_(meter_out),
        done_out_(done_out), faults_(faults),
        // How long phase 4 waits for an energized house's DispatchSignal after its
        // MeterStatus: the utility wrote it before grid_sim wrote the status, so only
        // transport delay is waited for.
        sample_wait_(std::min(10.0, s.runtime.phase_deadline_s / 2)) {
    if (!out_dir.empty()) {
      const std::string dir = out_dir + "/houses", me = dir + "/house_" + std::to_string(house_id);
      // Owner only, also where the folder was there before this process (main sets the umask).
      std::filesystem::create_directories(dir);
      std::error_code ignored;
      std::filesystem::permissions(dir, std::filesystem::perms::owner_all, std::filesystem::perm_options::replace, ignored);
      log_path_ = me + ".csv";
      state_path_ = me + ".state";
    }
    fresh_checkpoint_ = checkpointText(-1);
    if (!state_path_.empty() && std::filesystem::exists(state_path_)) {
      try {
        found_ = io::CheckpointReader::load(state_path_);
        found_note_ = "checkpoint after step " + std::to_string(found_->integer("agent.step"));
        found_->text("agent.run_id");
        found_->integer("agent.log_rows");
      } catch (const InputError& e) {
        found_.reset();
        log_.error("{}; starting as a new house", e.what());
        found_note_ = "checkpoint unreadable: a new house";
      }
    } else if (faults_.resume) {
      log_.warn("--resume: no checkpoint at {}; starting as a new house", state_path_.empty() ? "(no --out)" : state_path_);
      found_note_ = "no checkpoint: a new house";
    }
  }

  // The run's exit code once it is decided.
  const std::optional<int>& result() const { return result_; }
  // What the house says with its "ready": whether it has a checkpoint to go on from.
  const std::string& startNote() const { return found_note_; }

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
      // A cut link or a restart: wait for the clock to come back, up to the grace.
      if (!gone_since_) {
        gone_since_ = since_start;
        log_.warn("grid_sim is gone (SimClock writer lost); waiting up to {:.0f} s (runtime.restart_grace_s) for it",
                  s_.runtime.restart_grace_s);
      } else if (since_start - *gone_since_ > duration<double>(s_.runtime.restart_grace_s)) {
        log_.error("grid_sim has been gone for {:.0f} s (runtime.restart_grace_s); stopping", s_.runtime.restart_grace_s);
        result_ = kExitRuntimeError;
      }
    } else {
      if (gone_since_ && clock_seen_) log_.info("grid_sim's clock is back");
      gone_since_.reset();
      tryOperate();
    }
  }

 private:
  void onClock(const gei::msg::SimClock& clock) {
    if (!clock_seen_) adoptCheckpoint(clock.run_id());
    clock_seen_ = true;
    if (clock.phase() == 0) {
      log_.info("run finished at step {}", clock.step());
      result_ = kExitOk;
      return;
    }
    const int k = clock.step();
    if (clock.phase() == 2 && ranges_done_ < k) {
      if (k == faults_.crash_step && faults_.crash_phase == 2) crash(k, "its range");
      // A reference absence: silent for its steps, "back" in the last one.
      if (silent(k)) {
        if (k == faults_.absent_to) sayBack(k);
        return;
      }
      const auto& away = clock.absent_houses();
      if (std::find(away.begin(), away.end(), house_id_) != away.end()) {
        sayBack(k);
        return;
      }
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
    while (pending_step_ < 0) {
      const auto next = status_by_step_.upper_bound(operated_);
      if (next == status_by_step_.end()) return;
      const int k = next->first;
      if (silent(k)) {
        // A reference absence: nothing heard, nothing said.
      } else if (next->second.absent()) {
        // Counted absent for k (its range came too late): the step is undone, as if never begun.
        if (ranges_done_ == k) rollBack();
        sayBack(k);
      } else if (k == ranges_done_) {
        if (k == faults_.crash_step && faults_.crash_phase == 4) crash(k, "its operation");
        pending_step_ = k;
        pending_since_ = steady_clock::now();
        break;
      }
      // Else a step this house did not live (it was away): nothing to operate.
      status_by_step_.erase(next);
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
    keepStep(k);
    status_by_step_.erase(status_by_step_.begin(), status_by_step_.upper_bound(k));
    dispatch_by_step_.erase(dispatch_by_step_.begin(), dispatch_by_step_.upper_bound(k));
  }

  // At the first clock: go on from the checkpoint if this run wrote it, else start new.
  void adoptCheckpoint(std::uint64_t run_id) {
    run_id_ = run_id;
    if (found_) {
      const std::string theirs = found_->text("agent.run_id");
      if (theirs == std::to_string(run_id)) {
        try {
          house_.restoreCheckpoint(*found_);
          operated_ = ranges_done_ = static_cast<int>(found_->integer("agent.step"));
          log_rows_ = static_cast<int>(found_->integer("agent.log_rows"));
          last_checkpoint_ = checkpointText(operated_);
          keepLogRows(log_rows_);
          log_.info("resumed from {} after step {}", state_path_, operated_);
          return;
        } catch (const InputError& e) {
          log_.error("{}; starting as a new house", e.what());
        }
      } else {
        log_.warn("{} belongs to another run (run id {}, this run {}); starting as a new house", state_path_, theirs,
                  run_id);
      }
    }
    last_checkpoint_ = fresh_checkpoint_;
    keepLogRows(0);
  }

  // The private log holds the header and `rows` rows: the ones of the checkpoint's steps.
  void keepLogRows(int rows) {
    if (log_path_.empty()) return;
    std::vector<std::string> lines;
    if (rows > 0) {
      std::ifstream in(log_path_);
      std::string line;
      std::getline(in, line);  // the header
      while (static_cast<int>(lines.size()) < rows && std::getline(in, line)) lines.push_back(line);
      if (static_cast<int>(lines.size()) < rows)
        log_.warn("{} holds {} of the {} rows its checkpoint counts", log_path_, lines.size(), rows);
    }
    std::ofstream out(log_path_, std::ios::trunc);
    out << house_.logHeader() << "\n";
    for (const auto& l : lines) out << l << "\n";
    if (!out) log_.error("{}: cannot write the private log", log_path_);
  }

  io::CheckpointWriter checkpoint(int step) const {
    io::CheckpointWriter w;
    house_.saveCheckpoint(w);
    w.put("agent.run_id", std::to_string(run_id_));
    w.put("agent.step", step);
    w.put("agent.log_rows", log_rows_);
    return w;
  }
  std::string checkpointText(int step) const { return checkpoint(step).text(); }

  // After step k: its private log row, then the checkpoint (a crash between the two
  // leaves one row more than the checkpoint counts, and the resumed house drops it).
  void keepStep(int k) {
    ++log_rows_;
    if (!log_path_.empty()) {
      std::ofstream out(log_path_, std::ios::app);
      out << house_.lastLogLine() << "\n";
      if (!out) log_.error("{}: cannot append step {} to the private log", log_path_, k);
    }
    const auto w = checkpoint(k);
    last_checkpoint_ = w.text();
    if (state_path_.empty()) return;
    try {
      w.save(state_path_);
    } catch (const InputError& e) {
      log_.error("step {}: the checkpoint was not saved ({})", k, e.what());
    }
  }

  void rollBack() {
    house_.restoreCheckpoint(io::CheckpointReader::parse(last_checkpoint_, "the last checkpoint"));
    ranges_done_ = operated_;
  }

  bool silent(int k) const { return k >= faults_.absent_from && k <= faults_.absent_to; }

  void sayBack(int k) {
    if (back_said_ >= k) return;
    back_said_ = k;
    log_.warn("step {}: grid_sim counts this house absent; it says it is back", k);
    done_out_.write(k, 0, true, "back");
  }

  [[noreturn]] void crash(int k, const char* before) {
    log_.warn("step {}: --crash-at: killing itself before {}", k, before);
    log_.flush();
    std::raise(SIGKILL);
    std::abort();
  }

  const scenario::Scenario& s_;
  int house_id_;
  HouseBehaviour& house_;
  spdlog::logger& log_;
  dds::Writer<FlexibilityRangePubSubType>& range_out_;
  dds::Writer<MeterReadingPubSubType>& meter_out_;
  dds::StepDoneWriter& done_out_;
  AgentFaults faults_;
  duration<double> sample_wait_;
  std::string log_path_, state_path_;  // empty without --out
  std::optional<io::CheckpointReader> found_;  // the checkpoint found at the start
  std::string found_note_;
  std::string fresh_checkpoint_, last_checkpoint_;  // for a step undone (rollBack)
  std::uint64_t run_id_ = 0;
  int log_rows_ = 0;
  int back_said_ = -2;
  std::optional<duration<double>> gone_since_;  // since when grid_sim's clock writer is lost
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
  HouseLoop loop(scenario_, house_id_, *house_, *log_, range_out, meter_out, done_out, options_.out_dir, faults_);

  const std::string kind = house_->hasGei() ? "gei" : "passive";
  // The pid makes each process's "ready" its own: a resumed grid_sim tells a restart from history.
  const std::string ready = kind + "; pid " + std::to_string(::getpid());
  done_out.write(-1, 0, true, loop.startNote().empty() ? ready : ready + "; " + loop.startNote());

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
