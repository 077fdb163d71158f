#include "dashboard/core/DashboardModel.h"

namespace gei::dashboard {

DashboardModel::DashboardModel(nlohmann::json layout, Mode mode) : layout_(std::move(layout)), mode_(mode) {}

StepView& DashboardModel::at(int step, std::int64_t sim_time_s) {
  auto& v = steps_[step];
  v.step = step;
  v.sim_time_s = sim_time_s;
  return v;
}

void DashboardModel::changed() {
  ++version_;
  changed_.notify_all();
}

void DashboardModel::setClock(int step, std::int64_t, int phase) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (phase == 0) {
    finished_ = true;
  } else if (step < clock_step_ || (step == clock_step_ && phase <= phase_)) {
    return;  // an older clock arriving late
  }
  clock_step_ = phase == 0 ? clock_step_ : step;
  phase_ = phase;
  changed();
}

void DashboardModel::setGrid(int step, std::int64_t sim_time_s, GridView grid) {
  std::lock_guard<std::mutex> lock(mutex_);
  at(step, sim_time_s).grid = std::move(grid);
  changed();
}

void DashboardModel::setPlan(int step, PlanView plan) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& v = steps_[step];
  v.step = step;
  v.plan = std::move(plan);
  changed();
}

void DashboardModel::setEvents(int step, std::int64_t sim_time_s, EventsView events) {
  std::lock_guard<std::mutex> lock(mutex_);
  at(step, sim_time_s).events = std::move(events);
  changed();
}

void DashboardModel::setStepDone(const std::string& participant, int step, int phase, bool ok, const std::string& note) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_done_ = {{"participant", participant}, {"step", step}, {"phase", phase}, {"ok", ok}, {"note", note}};
  changed();
}

void DashboardModel::setRun(std::vector<StepView> steps, bool finished) {
  std::lock_guard<std::mutex> lock(mutex_);
  steps_.clear();
  for (auto& s : steps) steps_[s.step] = std::move(s);
  finished_ = finished;
  clock_step_ = steps_.empty() ? -1 : steps_.rbegin()->first;
  phase_ = finished ? 0 : -1;
  changed();
}

nlohmann::json DashboardModel::state() const {
  std::map<int, StepView> steps;
  nlohmann::json j;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    steps = steps_;
    j = {{"mode", mode_ == Mode::kLive ? "live" : "replay"},
         {"version", version_},
         {"clock_step", clock_step_},
         {"phase", phase_},
         {"finished", finished_},
         {"last_done", last_done_}};
  }
  // The step shown: the latest whose grid state is known.
  int current = -1;
  auto list = nlohmann::json::array();
  for (const auto& [k, v] : steps) {
    if (v.grid) current = k;
    list.push_back(toJson(v));
  }
  j["current_step"] = current;
  j["steps"] = std::move(list);
  return j;
}

std::uint64_t DashboardModel::version() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return version_;
}

std::uint64_t DashboardModel::waitNewer(std::uint64_t seen, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return version_ > seen || closed_; });
  return version_;
}

void DashboardModel::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  changed_.notify_all();
}

bool DashboardModel::closed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return closed_;
}

}  // namespace gei::dashboard
