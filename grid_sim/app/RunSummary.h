#pragma once
// summary.json: the run's outcome in a few numbers (issue fields; names are stable).
#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/scenario/Scenario.h"

namespace gei::gridsim {

class RunSummary {
 public:
  explicit RunSummary(const scenario::Scenario& s);
  // Called once per step with the state during the step.
  void step(int k, const std::vector<bool>& block_energized, const std::vector<bool>& switch_closed,
            bool tg_connected, int houses_served, double served_kwh);
  // A house counted absent from `step` (opens an interval unless one is open).
  void absent(int house_id, int step, const std::string& reason);
  // Each step a house is absent: energized or not, and what it drew at its last reading.
  void absentStep(int house_id, bool energized, double estimate_kwh);
  // The house is back from `step`: its open interval ends at step - 1.
  void back(int house_id, int step);
  // A process that said "ready" after the start: restarted, with what it said.
  void restarted(const std::string& who, int step, const std::string& note);
  void refused(int count) { refused_ += count; }
  // Everything else (later issues add fields); written as given.
  nlohmann::json& extra() { return extra_; }
  void write(const std::string& path, double wall_s) const;
  // What has been summed so far, for grid_sim's checkpoint (extra() is filled at the end).
  nlohmann::json state() const;
  void setState(const nlohmann::json& j);

 private:
  const scenario::Scenario& s_;
  std::vector<std::optional<int>> block_at_, switch_at_;
  std::optional<int> tg_at_;
  std::vector<int> houses_restored_;
  double restored_kwh_ = 0;
  struct Absence {
    int house = 0, since = 0;
    std::optional<int> until;  // the last absent step; none while still absent
    std::string reason;
    int energized_steps = 0;
    double unserved_kwh_estimate = 0;
  };
  std::vector<Absence> absences_;  // in the order they began
  nlohmann::json restarts_ = nlohmann::json::array();
  int refused_ = 0;
  nlohmann::json extra_ = nlohmann::json::object();
};

}  // namespace gei::gridsim
