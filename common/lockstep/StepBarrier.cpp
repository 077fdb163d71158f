#include "common/lockstep/StepBarrier.h"

namespace gei::lockstep {

void StepBarrier::begin(int step, int phase, std::vector<std::string> expected, Completion completion,
                        Clock::time_point deadline) {
  step_ = step;
  phase_ = phase;
  completion_ = completion;
  deadline_ = deadline;
  expected_ = std::set<std::string>(expected.begin(), expected.end());
  done_.clear();
  sampled_.clear();
  failed_.clear();
}

bool StepBarrier::stepDone(const std::string& participant, int step, int phase, bool ok) {
  if (step != step_ || phase != phase_ || !expected_.count(participant)) return false;
  done_.insert(participant);
  if (!ok) failed_.insert(participant);
  return true;
}

bool StepBarrier::sample(const std::string& participant, int step, int phase) {
  if (step != step_ || phase != phase_ || completion_ == Completion::kStepDone || !expected_.count(participant))
    return false;
  sampled_.insert(participant);
  return true;
}

StepBarrier::State StepBarrier::poll(Clock::time_point now) const {
  if (missing().empty()) return State::kComplete;
  return now >= deadline_ ? State::kTimedOut : State::kWaiting;
}

std::vector<Missing> StepBarrier::missing() const {
  std::vector<Missing> out;
  for (const auto& p : expected_) {
    const bool done = done_.count(p) > 0;
    const bool sampled = sampled_.count(p) > 0;
    switch (completion_) {
      case Completion::kStepDone:
        if (!done) out.push_back({p, "no StepDone"});
        break;
      case Completion::kSample:
        if (!sampled) out.push_back({p, done ? "StepDone but no sample" : "no sample"});
        break;
      case Completion::kStepDoneAndSample:
        if (!done && !sampled) out.push_back({p, "no StepDone and no sample"});
        else if (!done) out.push_back({p, "sample but no StepDone"});
        else if (!sampled) out.push_back({p, "StepDone but no sample"});
        break;
    }
  }
  return out;
}

std::vector<std::string> StepBarrier::failed() const {
  return {failed_.begin(), failed_.end()};
}

}  // namespace gei::lockstep
