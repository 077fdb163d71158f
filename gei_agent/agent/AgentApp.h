#pragma once
// The gei_agent process: one house on the DDS bus. It reads only its own MeterStatus and
// DispatchSignal (HouseReader), publishes its FlexibilityRange (phase 2) and MeterReading
// (phase 4), which stand for its StepDone (sent only with a note or a failure).
// After each step it appends its private log row and saves its checkpoint (houses/
// house_<id>.csv and .state); restarted, it goes on from the checkpoint when the run is
// the one that wrote it. A house grid_sim counts absent says "back" (StepDone phase 0)
// and stays quiet until grid_sim takes it back at the next step.
#include <spdlog/logger.h>

#include <atomic>
#include <memory>

#include "common/runtime/Node.h"
#include "common/scenario/Scenario.h"
#include "gei_agent/agent/HouseBehaviour.h"

namespace gei::agent {

// Restart and fault options of one house (gei_agent run --resume, --absent-steps, --crash-at).
struct AgentFaults {
  bool resume = false;       // a restart: say so when there is no checkpoint to go on from
  int absent_from = -1;      // a reference absence: silent for steps absent_from..absent_to
  int absent_to = -1;
  int crash_step = -1;       // kill -9 itself at this step, before its range (phase 2) or operation (4)
  int crash_phase = 0;
};

class AgentApp {
 public:
  AgentApp(const runtime::NodeOptions& options, scenario::Scenario scenario, int house_id,
           std::unique_ptr<HouseBehaviour> house, std::shared_ptr<spdlog::logger> log, AgentFaults faults = {});
  // Runs until the clock says the run is finished (returns kExitOk), grid_sim is lost or
  // never seen (kExitRuntimeError), or stop is set (kExitInterrupted).
  int run(const std::atomic<bool>& stop);

 private:
  runtime::NodeOptions options_;
  scenario::Scenario scenario_;
  int house_id_;
  std::unique_ptr<HouseBehaviour> house_;
  std::shared_ptr<spdlog::logger> log_;
  AgentFaults faults_;
};

// A dispatch is usable when it has the horizon's length and only finite values.
// Returns an empty string when valid, else why not.
std::string checkDispatch(const std::vector<double>& p_ref_kw, int horizon);

}  // namespace gei::agent
