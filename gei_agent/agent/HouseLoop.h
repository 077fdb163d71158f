#pragma once
// One house's side of the lockstep, without DDS: it is fed the samples it hears (clock,
// MeterStatus, DispatchSignal) and the time, and says its range, reading and StepDones
// through a HouseOutbox. The agent process wires it to its topics (AgentApp).
#include <spdlog/logger.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/io/Checkpoint.h"
#include "common/scenario/Scenario.h"
#include "gei_agent/agent/HouseBehaviour.h"
#include "idl/GeiTopics.h"

namespace gei::agent {

// Restart and fault options of one house (gei_agent run --resume, --absent-steps, --crash-at).
struct AgentFaults {
  bool resume = false;       // a restart: say so when there is no checkpoint to go on from
  int absent_from = -1;      // a reference absence: silent for steps absent_from..absent_to
  int absent_to = -1;
  int crash_step = -1;       // kill -9 itself at this step, before its range (phase 2) or operation (4)
  int crash_phase = 0;
};

// A dispatch is usable when it has the horizon's length and only finite values.
// Returns an empty string when valid, else why not.
std::string checkDispatch(const std::vector<double>& p_ref_kw, int horizon);


// Where a house's loop sends what it says: the agent puts its DDS writers behind it, a
// test a recorder. Each returns false when the sample was not taken.
class HouseOutbox {
 public:
  virtual ~HouseOutbox() = default;
  virtual bool range(const gei::msg::FlexibilityRange& r) = 0;
  virtual bool reading(const gei::msg::MeterReading& m) = 0;
  // StepDone of phase `phase` of step `step` (step -1 phase 0: "ready"; phase 0: "back").
  virtual bool done(int step, int phase, bool ok, const std::string& note = "") = 0;
};

// Fed with samples as they arrive (on Fast DDS's receive thread) and with the time (on the
// main thread); the caller serializes the calls.
class HouseLoop {
 public:
  // out_dir: where its private log and checkpoint go (houses/house_<id>.csv, .state);
  // empty for none. A checkpoint found there is adopted at the first clock of its run.
  HouseLoop(const scenario::Scenario& s, int house_id, HouseBehaviour& house, spdlog::logger& log,
            HouseOutbox& out, const std::string& out_dir, AgentFaults faults);

  // The run's exit code once it is decided.
  const std::optional<int>& result() const { return result_; }
  // What the house says with its "ready": whether it has a checkpoint to go on from.
  const std::string& startNote() const { return found_note_; }

  void onClocks(const std::vector<gei::msg::SimClock>& clocks);
  void onStatus(std::vector<gei::msg::MeterStatus> samples);
  void onDispatch(std::vector<gei::msg::DispatchSignal> samples);
  // The clock's own checks: grid_sim never seen or gone, and phase 4's wait for samples.
  void onTimer(std::chrono::duration<double> since_start, bool grid_sim_gone);

  // Still counted absent at kUnheardBacks clocks in a row, saying "back" at each: grid_sim
  // does not hear this house (seen after a Discovery Server restart, Fast-DDS#2534: grid_sim
  // never matched a restarted house's writers while the house heard grid_sim). The agent
  // then joins the bus again with a new participant and calls rejoined().
  //
  // Also at once when counted absent after hearing nothing for longer than its participant's
  // lease (a cut link): the Discovery Server and the hubs have dropped the participant while
  // it, a Discovery Server client, kept theirs, and Fast DDS 2.9 can hold the endpoints
  // matched again across such a one-sided drop for several heartbeats (a house back from an
  // 11 s cut had its MeterStatus or DispatchSignal 9-12 s late in 4 of 16 runs). A new
  // participant starts clean.
  static constexpr int kUnheardBacks = 3;
  void rejoinAfterSilence(std::chrono::duration<double> lease) { lease_ = lease; }
  bool wantsRejoin() const { return backs_in_a_row_ >= kUnheardBacks || rejoin_now_; }
  // The new participant says "back" again: the old one's may have left with it.
  void rejoined() {
    backs_in_a_row_ = 0;
    back_said_ = -2;
    rejoin_now_ = false;
    silence_ = std::chrono::duration<double>(0);
  }

 private:
  void onClock(const gei::msg::SimClock& clock);

  // Phase 4 of step k begins for this house with its MeterStatus for k (grid_sim writes it
  // once the plan is applied; the houses do not hear the phase-4 clock, ClockPartitions.h):
  // operate then, once the DispatchSignal is in hand too if energized, or after a short wait.
  void tryOperate();

  // At the first clock: go on from the checkpoint if this run wrote it, else start new
  // (without a checkpoint the house started new already).
  void adoptCheckpoint(std::uint64_t run_id);

  // The private log holds the header and `rows` rows: the ones of the checkpoint's steps.
  void keepLogRows(int rows);

  io::CheckpointWriter checkpoint(int step) const;
  std::string checkpointText(int step) const { return checkpoint(step).text(); }

  // After step k: its private log row, then the checkpoint (a crash between the two
  // leaves one row more than the checkpoint counts, and the resumed house drops it).
  void keepStep(int k);

  void rollBack();

  bool silent(int k) const { return k >= faults_.absent_from && k <= faults_.absent_to; }

  void sayBack(int k);

  // A sample is in: silence_ is the longest time nothing was heard since this house last
  // sent a range (its first sample after a cut need not be one that counts it absent).
  void heard();

  [[noreturn]] void crash(int k, const char* before);

  const scenario::Scenario& s_;
  int house_id_;
  HouseBehaviour& house_;
  spdlog::logger& log_;
  HouseOutbox& out_;
  AgentFaults faults_;
  std::chrono::duration<double> sample_wait_;
  std::string log_path_, state_path_;  // empty without --out
  std::ofstream log_file_;  // the private log, held open for appending (one row a step)
  std::optional<io::CheckpointReader> found_;  // the checkpoint found at the start
  std::string found_note_;
  std::string fresh_checkpoint_, last_checkpoint_;  // for a step undone (rollBack)
  std::uint64_t run_id_ = 0;
  int log_rows_ = 0;
  int back_said_ = -2;
  int backs_in_a_row_ = 0;  // consecutive steps it said "back" at
  std::optional<std::chrono::duration<double>> lease_;  // rejoinAfterSilence
  std::optional<std::chrono::steady_clock::time_point> last_heard_;
  std::chrono::duration<double> silence_{0};
  bool rejoin_now_ = false;
  std::optional<std::chrono::duration<double>> gone_since_;  // since when grid_sim's clock writer is lost
  std::map<int, gei::msg::MeterStatus> status_by_step_;
  std::map<int, gei::msg::DispatchSignal> dispatch_by_step_;
  // The last served dispatch it followed, and its step: a served step whose own dispatch
  // does not come (the utility died before sending it) follows this one's later intervals.
  int held_step_ = -1;
  std::vector<double> held_kw_;
  int ranges_done_ = -1, operated_ = -1;
  bool clock_seen_ = false;
  // The step whose operation (phase 4) is pending, or -1, and since when.
  int pending_step_ = -1;
  std::chrono::steady_clock::time_point pending_since_{};
  // A resumed house logs, at its first operation, when its first clock and status came
  // (after its start): what a restart waited for, when one misses a deadline.
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> first_clock_at_, first_status_at_;
  bool resumed_ = false;
  std::optional<int> result_;
};

}  // namespace gei::agent
