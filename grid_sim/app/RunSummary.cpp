#include "grid_sim/app/RunSummary.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "common/scenario/ScenarioLoader.h"

namespace gei::gridsim {

RunSummary::RunSummary(const scenario::Scenario& s)
    : s_(s), block_at_(s.blocks.size()), switch_at_(s.switches.size()) {}

void RunSummary::step(int k, const std::vector<bool>& blocks, const std::vector<bool>& switches,
                      bool tg_connected, int houses_served, double served_kwh) {
  for (size_t b = 0; b < blocks.size(); ++b)
    if (blocks[b] && !block_at_[b]) block_at_[b] = k;
  for (size_t i = 0; i < switches.size(); ++i)
    if (switches[i] && !switch_at_[i]) switch_at_[i] = k;
  if (tg_connected && !tg_at_) tg_at_ = k;
  houses_restored_.push_back(houses_served);
  restored_kwh_ += served_kwh;
}

namespace {
template <typename V>
auto openAbsence(V& absences, int house_id) {
  return std::find_if(absences.begin(), absences.end(), [&](const auto& a) { return a.house == house_id && !a.until; });
}
}  // namespace

void RunSummary::absent(int house_id, int step, const std::string& reason) {
  if (openAbsence(absences_, house_id) == absences_.end()) absences_.push_back({house_id, step, std::nullopt, reason});
}

void RunSummary::absentStep(int house_id, bool energized, double estimate_kwh) {
  const auto a = openAbsence(absences_, house_id);
  if (a == absences_.end() || !energized) return;
  ++a->energized_steps;
  a->unserved_kwh_estimate += estimate_kwh;
}

void RunSummary::back(int house_id, int step) {
  if (const auto a = openAbsence(absences_, house_id); a != absences_.end()) a->until = step - 1;
}

void RunSummary::restarted(const std::string& who, int step, const std::string& note) {
  restarts_.push_back({{"who", who}, {"step", step}, {"said", note}});
}

void RunSummary::write(const std::string& path, double wall_s) const {
  using nlohmann::json;
  auto clock = [&](const std::optional<int>& k) -> json {
    return k ? json(formatClock(s_.stepTime(*k))) : json(nullptr);
  };
  json j;
  j["scenario"] = s_.name;
  j["seed"] = s_.seed;
  j["steps"] = s_.steps();
  j["houses"] = s_.houses.size();
  j["gei_houses"] = scenario::geiHouses(s_).size();
  j["penetration"] = s_.gei_penetration_pct;
  j["controller"] = s_.controller == scenario::ControllerKind::kMpc ? "mpc" : "greedy";
  json blocks = json::object(), switches = json::object();
  for (size_t b = 0; b < s_.blocks.size(); ++b) blocks[s_.blocks[b].name] = clock(block_at_[b]);
  for (size_t i = 0; i < s_.switches.size(); ++i) switches[s_.switches[i].name] = clock(switch_at_[i]);
  j["block_energized_at"] = blocks;
  j["switch_closed_at"] = switches;
  j["tg_synchronized_at"] = clock(tg_at_);
  j["houses_restored"] = houses_restored_;
  j["restored_load_kwh"] = std::round(restored_kwh_ * 1000.0) / 1000.0;
  // Each absence of a house: its steps, and the energy it was not served while its meter
  // was energized, estimated from its last reading (the house's own data never comes).
  json absent = json::array();
  for (const auto& a : absences_)
    absent.push_back({{"house", a.house},
                      {"since_step", a.since},
                      {"until_step", a.until ? json(*a.until) : json(nullptr)},
                      {"steps", (a.until ? *a.until + 1 : s_.steps()) - std::max(a.since, 0)},
                      {"reason", a.reason},
                      {"energized_steps", a.energized_steps},
                      {"unserved_kwh_estimate", std::round(a.unserved_kwh_estimate * 1000.0) / 1000.0}});
  j["absent_houses"] = absent;
  j["restarts"] = restarts_;
  j["refused_commands"] = refused_;
  for (const auto& [key, value] : extra_.items()) j[key] = value;
  j["wall_s"] = std::round(wall_s * 100.0) / 100.0;
  std::ofstream(path) << j.dump(2) << "\n";
}

nlohmann::json RunSummary::state() const {
  using nlohmann::json;
  auto steps = [](const std::vector<std::optional<int>>& v) {
    json a = json::array();
    for (const auto& k : v) a.push_back(k ? json(*k) : json(nullptr));
    return a;
  };
  json absences = json::array();
  for (const auto& a : absences_)
    absences.push_back({a.house, a.since, a.until ? json(*a.until) : json(nullptr), a.reason, a.energized_steps,
                        a.unserved_kwh_estimate});
  return {{"block_at", steps(block_at_)}, {"switch_at", steps(switch_at_)},
          {"tg_at", tg_at_ ? json(*tg_at_) : json(nullptr)}, {"houses_restored", houses_restored_},
          {"restored_kwh", restored_kwh_}, {"absences", absences}, {"refused", refused_}, {"restarts", restarts_}};
}

void RunSummary::setState(const nlohmann::json& j) {
  auto steps = [](const nlohmann::json& a, std::vector<std::optional<int>>& v) {
    if (a.size() != v.size()) throw std::invalid_argument("summary state: the scenario's block or switch count differs");
    for (size_t i = 0; i < v.size(); ++i) v[i] = a[i].is_null() ? std::nullopt : std::optional<int>(a[i].get<int>());
  };
  steps(j.at("block_at"), block_at_);
  steps(j.at("switch_at"), switch_at_);
  tg_at_ = j.at("tg_at").is_null() ? std::nullopt : std::optional<int>(j.at("tg_at").get<int>());
  j.at("houses_restored").get_to(houses_restored_);
  j.at("restored_kwh").get_to(restored_kwh_);
  absences_.clear();
  for (const auto& a : j.at("absences"))
    absences_.push_back({a[0].get<int>(), a[1].get<int>(), a[2].is_null() ? std::nullopt : std::optional<int>(a[2].get<int>()),
                         a[3].get<std::string>(), a[4].get<int>(), a[5].get<double>()});
  j.at("refused").get_to(refused_);
  restarts_ = j.at("restarts");
}

}  // namespace gei::gridsim
