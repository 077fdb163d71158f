#pragma once
// The gei_agent process: one house on the DDS bus. It reads only its own MeterStatus and
// DispatchSignal (HouseReader), publishes its FlexibilityRange (phase 2) and MeterReading
// (phase 4), which stand for its StepDone (sent only with a note or a failure).
#include <spdlog/logger.h>

#include <atomic>
#include <memory>

#include "common/runtime/Node.h"
#include "common/scenario/Scenario.h"
#include "gei_agent/agent/HouseBehaviour.h"

namespace gei::agent {

class AgentApp {
 public:
  AgentApp(const runtime::NodeOptions& options, scenario::Scenario scenario, int house_id,
           std::unique_ptr<HouseBehaviour> house, std::shared_ptr<spdlog::logger> log);
  // Runs until the clock says the run is finished (returns kExitOk), grid_sim is lost or
  // never seen (kExitRuntimeError), or stop is set (kExitInterrupted).
  int run(const std::atomic<bool>& stop);

 private:
  runtime::NodeOptions options_;
  scenario::Scenario scenario_;
  int house_id_;
  std::unique_ptr<HouseBehaviour> house_;
  std::shared_ptr<spdlog::logger> log_;
};

// A dispatch is usable when it has the horizon's length and only finite values.
// Returns an empty string when valid, else why not.
std::string checkDispatch(const std::vector<double>& p_ref_kw, int horizon);

}  // namespace gei::agent
