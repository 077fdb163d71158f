#pragma once
// The barrier at the end of each phase of a step (DESIGN.md "One step, in lockstep").
// Plain logic, no DDS: the process feeds it the StepDone messages and the data samples
// it receives, and asks whether the phase is complete or its deadline passed.
//
// What counts as arrived is set per phase (Completion): its StepDone(step, phase); or that
// and its data sample for the step (DDS orders nothing across topics, so a StepDone can
// overtake the sample it announces); or the data sample alone, standing for the StepDone
// (a house's range or meter reading: one datagram fewer per house and phase; the house
// still sends a StepDone when it has something to report, ok=false or a note).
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

enum class Completion { kStepDone, kStepDoneAndSample, kSample };

class StepBarrier {
 public:
  enum class State { kWaiting, kComplete, kTimedOut };

  // Starts waiting for step/phase from `expected` (participant names).
  void begin(int step, int phase, std::vector<std::string> expected, Completion completion,
             Clock::time_point deadline);

  // Feed messages. Anything for another step/phase or from an unexpected participant is
  // ignored and reported by the return value (false) so the caller can log it. A sample
  // names the phase whose data it is (2 ranges, 3 plan, 4 meter readings).
  bool stepDone(const std::string& participant, int step, int phase, bool ok);
  bool sample(const std::string& participant, int step, int phase);

  State poll(Clock::time_point now) const;
  // Who has not arrived (meaningful while waiting or after a time-out), by name.
  std::vector<Missing> missing() const;
  // Participants whose StepDone said ok=false (they finished the phase, but failed).
  std::vector<std::string> failed() const;
  int step() const { return step_; }
  int phase() const { return phase_; }
  Clock::time_point deadline() const { return deadline_; }

 private:
  int step_ = -1;
  int phase_ = -1;
  Completion completion_ = Completion::kStepDone;
  Clock::time_point deadline_{};
  std::set<std::string> expected_;
  std::set<std::string> done_;
  std::set<std::string> sampled_;
  std::set<std::string> failed_;
};

}  // namespace gei::lockstep
