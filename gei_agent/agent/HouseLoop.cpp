#include "gei_agent/agent/HouseLoop.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/core/Error.h"
#include "common/core/ExitCode.h"

namespace gei::agent {

using namespace std::chrono;

std::string checkDispatch(const std::vector<double>& p, int horizon) {
  if (static_cast<int>(p.size()) != horizon)
    return "wrong length " + std::to_string(p.size()) + " (expected " + std::to_string(horizon) + ")";
  for (size_t j = 0; j < p.size(); ++j)
    if (!std::isfinite(p[j])) return "non-finite value at interval " + std::to_string(j + 1);
  return {};
}

HouseLoop::HouseLoop(const scenario::Scenario& s, int house_id, HouseBehaviour& house, spdlog::logger& log,
                     HouseOutbox& out, const std::string& out_dir, AgentFaults faults)
    : s_(s), house_id_(house_id), house_(house), log_(log), out_(out), faults_(faults),
      // How long phase 4 waits for an energized house's DispatchSignal after its
      // MeterStatus: the utility wrote it before grid_sim wrote the status, so only
      // transport delay is waited for.
      sample_wait_(std::min(10.0, s.runtime.phase_deadline_s / 2)) {
  if (!out_dir.empty()) {
    // A folder per house: what a house writes after every step stays out of the other
    // houses' way (file creation in one folder shared by a node's houses queued on its lock).
    const std::string houses = out_dir + "/houses", mine = houses + "/house_" + std::to_string(house_id);
    std::filesystem::create_directories(mine);
    // Owner only, also where the folders were there before this process (main sets the umask).
    std::error_code ignored;
    for (const auto& dir : {houses, mine})
      std::filesystem::permissions(dir, std::filesystem::perms::owner_all, std::filesystem::perm_options::replace,
                                   ignored);
    log_path_ = mine + "/log.csv";
    state_path_ = mine + "/state";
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
  // Nothing to decide at the first clock: the private log starts now, so that creating it
  // is start-up work, not the first ranges phase's (about 0.15 ms of CPU per house here).
  if (!found_) keepLogRows(0);
}

void HouseLoop::heard() {
  const auto now = steady_clock::now();
  if (last_heard_) silence_ = std::max(silence_, duration<double>(now - *last_heard_));
  last_heard_ = now;
}

void HouseLoop::onClocks(const std::vector<gei::msg::SimClock>& clocks) {
  heard();
  for (const auto& c : clocks)
    if (!result_) onClock(c);
  tryOperate();
}

void HouseLoop::onStatus(std::vector<gei::msg::MeterStatus> samples) {
  heard();
  if (!first_status_at_ && !samples.empty()) first_status_at_ = steady_clock::now();
  for (auto& m : samples) status_by_step_[m.step()] = std::move(m);
  tryOperate();
}

void HouseLoop::onDispatch(std::vector<gei::msg::DispatchSignal> samples) {
  heard();
  for (auto& d : samples) dispatch_by_step_[d.step()] = std::move(d);
  tryOperate();
}

void HouseLoop::onTimer(duration<double> since_start, bool grid_sim_gone) {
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

void HouseLoop::onClock(const gei::msg::SimClock& clock) {
  if (!clock_seen_) {
    first_clock_at_ = steady_clock::now();
    adoptCheckpoint(clock.run_id());
  }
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
    if (range.fallback) out_.done(k, 2, true, "range fallback");
    if (!out_.range(r)) {
      log_.error("step {}: FlexibilityRange rejected by the middleware", k);
      out_.done(k, 2, false, "FlexibilityRange rejected by the middleware");
    }
    ranges_done_ = k;
    silence_ = duration<double>(0);  // taking part again: earlier silences are over
    if (k == faults_.crash_step && faults_.crash_phase == 3) crash(k, "its dispatch (its range sent)");
  }
}

void HouseLoop::tryOperate() {
  // Before the first clock the checkpoint is not adopted yet: which step is next is unknown.
  if (result_ || !clock_seen_) return;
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
    } else if (k > ranges_done_) {
      // Its step's ranges clock is not in yet: after a restart, DDS history can bring the
      // status first. Wait for it (a later step's clock makes this status an old one).
      return;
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
  std::vector<double> carried;
  if (energized && dp != dispatch_by_step_.end() && dp->second.served()) {
    const auto why = checkDispatch(dp->second.p_ref_kw(), s_.horizon);
    if (why.empty()) {
      dispatch = &dp->second.p_ref_kw();
      held_step_ = k;
      held_kw_ = *dispatch;
    } else {
      note = "dispatch rejected: " + why;
      log_.warn("step {}: {}", k, note);
    }
  } else if (energized && dp == dispatch_by_step_.end() && held_step_ >= 0 && k - held_step_ < s_.horizon &&
             static_cast<int>(held_kw_.size()) == s_.horizon) {
    // Served without a dispatch: the last one's plan for this step on (its last interval
    // repeated at the end), which the house checks against this step's range as any.
    for (int j = 0; j < s_.horizon; ++j)
      carried.push_back(held_kw_[static_cast<std::size_t>(std::min(j + k - held_step_, s_.horizon - 1))]);
    dispatch = &carried;
    note = "no dispatch for step " + std::to_string(k) + ": following step " + std::to_string(held_step_) + "'s";
    log_.warn("step {}: {}", k, note);
  }
  auto meter = house_.operate(s_.stepTime(k), s_.dt_s, energized, dispatch);
  if (!meter.note.empty()) note += (note.empty() ? "" : "; ") + meter.note;
  gei::msg::MeterReading m;
  m.house_id(house_id_);
  m.step(k);
  m.p_kw(meter.p_kw);
  m.q_kvar(meter.q_kvar);
  // As in phase 2: the reading stands for the StepDone, sent (first) only with a note.
  if (!note.empty()) out_.done(k, 4, true, note);
  if (resumed_) {
    resumed_ = false;
    const auto since_start = [&](std::optional<steady_clock::time_point> t) {
      return t ? duration<double>(*t - started_).count() : -1.0;
    };
    log_.info("step {}: first operation after resuming, {:.2f} s after the start (first clock at {:.2f} s, "
              "first status at {:.2f} s, dispatch {})",
              k, duration<double>(steady_clock::now() - started_).count(), since_start(first_clock_at_),
              since_start(first_status_at_), dp != dispatch_by_step_.end() ? "received" : "not received");
  }
  if (!out_.reading(m)) {
    log_.error("step {}: MeterReading rejected by the middleware", k);
    out_.done(k, 4, false, "MeterReading rejected by the middleware");
  }
  operated_ = k;
  pending_step_ = -1;
  keepStep(k);
  status_by_step_.erase(status_by_step_.begin(), status_by_step_.upper_bound(k));
  dispatch_by_step_.erase(dispatch_by_step_.begin(), dispatch_by_step_.upper_bound(k));
}

void HouseLoop::adoptCheckpoint(std::uint64_t run_id) {
  run_id_ = run_id;
  if (found_) {
    const std::string theirs = found_->text("agent.run_id");
    if (theirs == std::to_string(run_id)) {
      try {
        house_.restoreCheckpoint(*found_);
        operated_ = ranges_done_ = static_cast<int>(found_->integer("agent.step"));
        log_rows_ = static_cast<int>(found_->integer("agent.log_rows"));
        held_step_ = static_cast<int>(found_->integer("agent.held_step"));
        held_kw_ = found_->numbers("agent.held_kw");
        last_checkpoint_ = checkpointText(operated_);
        keepLogRows(log_rows_);
        log_.info("resumed from {} after step {}", state_path_, operated_);
        resumed_ = true;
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
  if (found_) keepLogRows(0);  // else started with the house (HouseLoop())
}

void HouseLoop::keepLogRows(int rows) {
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
  log_file_.close();
  log_file_.clear();
  {
    std::ofstream out(log_path_, std::ios::trunc);
    out << house_.logHeader() << "\n";
    for (const auto& l : lines) out << l << "\n";
    if (!out) log_.error("{}: cannot write the private log", log_path_);
  }
  log_file_.open(log_path_, std::ios::app);
}

io::CheckpointWriter HouseLoop::checkpoint(int step) const {
  io::CheckpointWriter w;
  house_.saveCheckpoint(w);
  w.put("agent.run_id", std::to_string(run_id_));
  w.put("agent.step", step);
  w.put("agent.log_rows", log_rows_);
  w.put("agent.held_step", held_step_);
  w.put("agent.held_kw", held_kw_);
  return w;
}

void HouseLoop::keepStep(int k) {
  ++log_rows_;
  if (!log_path_.empty()) {
    log_file_ << house_.lastLogLine() << "\n";
    log_file_.flush();  // in the file before the checkpoint counts it
    if (!log_file_) log_.error("{}: cannot append step {} to the private log", log_path_, k);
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

void HouseLoop::rollBack() {
  house_.restoreCheckpoint(io::CheckpointReader::parse(last_checkpoint_, "the last checkpoint"));
  ranges_done_ = operated_;
}

void HouseLoop::sayBack(int k) {
  if (back_said_ >= k) return;
  backs_in_a_row_ = back_said_ == k - 1 ? backs_in_a_row_ + 1 : 1;
  back_said_ = k;
  if (lease_ && silence_ > *lease_ && !rejoin_now_) {
    rejoin_now_ = true;
    log_.warn("step {}: counted absent after {:.1f} s unheard, more than the participant's lease ({:.0f} s): the others "
              "have dropped this participant",
              k, silence_.count(), lease_->count());
  }
  if (backs_in_a_row_ >= kUnheardBacks)
    log_.warn("step {}: still counted absent after saying it is back {} steps in a row: grid_sim does not hear it", k,
              backs_in_a_row_);
  log_.warn("step {}: grid_sim counts this house absent; it says it is back", k);
  out_.done(k, 0, true, "back");
}

void HouseLoop::crash(int k, const char* before) {
  log_.warn("step {}: --crash-at: killing itself before {}", k, before);
  log_.flush();
  std::raise(SIGKILL);
  std::abort();
}

}  // namespace gei::agent
