#pragma once
// The barrier at the end of each phase of a step (DESIGN.md "One step, in lockstep").
// Plain logic, no DDS: the process feeds it the StepDone messages and the data samples
// it receives, and asks whether the phase is complete or its deadline passed.
//
// A participant counts as arrived only when BOTH its StepDone(step, phase) and, where the
// phase expects one, its data sample for that step are in hand: DDS orders nothing across
// topics, so a StepDone can overtake the sample it announces.
#include <chrono>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace gei::lockstep {

using Clock = std::chrono::steady_clock;

struct Missing {
  std::string participant;
  std::string reason;  // "no StepDone", "StepDone but no sample", ...
};

class StepBarrier {
 public:
  enum class State { kWaiting, kComplete, kTimedOut };

  // Starts waiting for step/phase from `expected` (participant names). With
  // `needs_sample`, each must also deliver a data sample for the step.
  void begin(int step, int phase, std::vector<std::string> expected, bool needs_sample,
             Clock::time_point deadline);

  // Feed messages. Anything for another step/phase or from an unexpected participant is
  // ignored and reported by the return value (false) so the caller can log it.
  bool stepDone(const std::string& participant, int step, int phase, bool ok);
  bool sample(const std::string& participant, int step);

  State poll(Clock::time_point now) const;
  // Who has not arrived (meaningful while waiting or after a time-out), by name.
  std::vector<Missing> missing() const;
  // Participants whose StepDone said ok=false (they finished the phase, but failed).
  std::vector<std::string> failed() const;
  int step() const { return step_; }
  int phase() const { return phase_; }

 private:
  int step_ = -1;
  int phase_ = -1;
  bool needs_sample_ = false;
  Clock::time_point deadline_{};
  std::set<std::string> expected_;
  std::set<std::string> done_;
  std::set<std::string> sampled_;
  std::set<std::string> failed_;
};

}  // namespace gei::lockstep
