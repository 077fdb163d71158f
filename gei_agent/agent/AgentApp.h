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
#include "gei_agent/agent/HouseLoop.h"

namespace gei::agent {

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

}  // namespace gei::agent
