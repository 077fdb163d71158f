#pragma once
// The dashboard's state, shared between the threads that fill it (Fast DDS's receive
// threads live, the loader in replay) and the HTTP threads that show it. Updates take the
// lock for a copy into a map; readers copy out under the lock and build their JSON
// outside it, so a feed never waits on a viewer.
#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "dashboard/core/StepView.h"

namespace gei::dashboard {

enum class Mode { kLive, kReplay };

class DashboardModel {
 public:
  DashboardModel(nlohmann::json layout, Mode mode);

  // Live feed. phase 0 means the run is over.
  void setClock(int step, std::int64_t sim_time_s, int phase);
  void setGrid(int step, std::int64_t sim_time_s, GridView grid);
  void setPlan(int step, PlanView plan);
  void setEvents(int step, std::int64_t sim_time_s, EventsView events);
  // The last StepDone heard from a hub (grid_sim's barrier partner: the utility).
  void setStepDone(const std::string& participant, int step, int phase, bool ok, const std::string& note);
  // Replay: every step at once.
  void setRun(std::vector<StepView> steps, bool finished);

  const nlohmann::json& layout() const { return layout_; }
  // The whole state: mode, clock, every step so far (oldest first), a version that grows
  // with each change.
  nlohmann::json state() const;
  std::uint64_t version() const;
  // Sleeps until the version passes `seen`, the timeout passes or close(); the version.
  std::uint64_t waitNewer(std::uint64_t seen, std::chrono::milliseconds timeout) const;
  // Wakes every waiter for good (the server is stopping).
  void close();
  bool closed() const;

 private:
  StepView& at(int step, std::int64_t sim_time_s);  // lock held
  void changed();                                   // lock held

  const nlohmann::json layout_;
  const Mode mode_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<int, StepView> steps_;
  int clock_step_ = -1;
  int phase_ = -1;  // -1: no clock heard yet
  bool finished_ = false;
  nlohmann::json last_done_;
  std::uint64_t version_ = 0;
  bool closed_ = false;
};

}  // namespace gei::dashboard
