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
  void absent(int house_id, int step, const std::string& reason);
  void refused(int count) { refused_ += count; }
  // Everything else (later issues add fields); written as given.
  nlohmann::json& extra() { return extra_; }
  void write(const std::string& path, double wall_s) const;

 private:
  const scenario::Scenario& s_;
  std::vector<std::optional<int>> block_at_, switch_at_;
  std::optional<int> tg_at_;
  std::vector<int> houses_restored_;
  double restored_kwh_ = 0;
  std::map<int, std::pair<int, std::string>> absent_;
  int refused_ = 0;
  nlohmann::json extra_ = nlohmann::json::object();
};

}  // namespace gei::gridsim
