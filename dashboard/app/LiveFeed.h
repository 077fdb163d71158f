#pragma once
// The dashboard's DDS side: one participant that only reads (GridState, SimClock in the
// utility's partition, ControlPlan, GridEvents and the hubs' StepDone; never a house topic,
// and no writer at all). With DDS Security it is the read-only "observer" identity of
// make_security.sh. Its readers hand samples to the model on Fast DDS's receive threads;
// the model only copies them, so the run's writers never wait on the dashboard.
#include <memory>
#include <string>

#include "dashboard/core/DashboardModel.h"

namespace gei::dashboard {

struct LiveOptions {
  int domain_id = 0;
  std::string qos_file;
  std::string security_dir;  // empty: GEI_SECURITY_DIR, if set
};

class LiveFeed {
 public:
  // Throws std::runtime_error when a DDS entity cannot be created.
  LiveFeed(const LiveOptions& options, DashboardModel& model);
  ~LiveFeed();
  LiveFeed(const LiveFeed&) = delete;
  LiveFeed& operator=(const LiveFeed&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gei::dashboard
