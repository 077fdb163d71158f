#pragma once
// Every sample of every topic into the run folder, one CSV per topic (the nested parts of
// GridState in their own files), rows sorted by step and key so that two runs of the
// same scenario and seed give identical files. Files are flushed after every step: a
// crash loses nothing already recorded.
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/io/CsvWriter.h"
#include "common/scenario/Scenario.h"
#include "idl/GeiTopics.h"

namespace gei::gridsim {

struct StepRecord {
  int step = 0;
  std::vector<gei::msg::SimClock> clocks;
  gei::msg::GridState grid;  // at the start of the step
  std::map<int, gei::msg::MeterStatus> status;
  std::map<int, gei::msg::FlexibilityRange> ranges;
  std::map<int, gei::msg::DispatchSignal> dispatch;
  std::set<int> dispatch_chunks;     // DispatchLog chunks received
  int dispatch_chunks_expected = -1;  // as their senders say; -1 before the first
  bool dispatchComplete() const {
    return dispatch_chunks_expected >= 0 && static_cast<int>(dispatch_chunks.size()) >= dispatch_chunks_expected;
  }
  std::map<int, gei::msg::MeterReading> meter;
  std::optional<gei::msg::ControlPlan> plan;
  std::vector<gei::msg::StepDone> done;
  std::vector<std::pair<std::string, std::string>> refusals;  // subject, reason
};

class Recorder {
 public:
  // resume_through >= -1: a resumed run; each file keeps its rows through that step.
  Recorder(const std::string& dir, const scenario::Scenario& s, std::optional<int> resume_through = std::nullopt);
  void record(const StepRecord& r);
  // The houses.csv summary line per house and step (issue: experiments).
  void recordHouses(const StepRecord& r, const std::vector<int>& gei_houses,
                    const std::vector<int>& served_during_step);
  // GridEvents.csv: the step in aggregate, as viewers get it.
  void recordEvents(const gei::msg::GridEvents& e);

 private:
  std::unique_ptr<io::CsvWriter> open(const std::string& file, const std::vector<std::string>& header);
  std::string dir_;
  const scenario::Scenario& s_;
  std::optional<int> resume_through_;
  std::map<std::string, std::unique_ptr<io::CsvWriter>> csv_;
};

}  // namespace gei::gridsim
