#include "gei_agent/agent/PassiveHouse.h"

#include <filesystem>

#include "common/io/CsvWriter.h"
#include "gei_agent/house/Forecast.h"

namespace gei::agent {

PassiveHouse::PassiveHouse(house::HouseParams params, profiles::DayProfiles profiles,
                           std::uint64_t seed)
    : params_(std::move(params)), profiles_(std::move(profiles)), seed_(seed) {}

state::FlexRange PassiveHouse::estimateRange(SimSeconds t_k, int dt_s, int horizon) {
  state::FlexRange r;
  for (int j = 0; j < horizon; ++j) {
    const double kw =
        house::passiveLoadKw(params_, profiles_, t_k + SimSeconds{j} * dt_s, true, seed_);
    r.lower_kw.push_back(kw);
    r.upper_kw.push_back(kw);
  }
  return r;
}

MeterOutcome PassiveHouse::operate(SimSeconds t_k, int, bool served, const std::vector<double>*) {
  const double load = house::passiveLoadKw(params_, profiles_, t_k, false, seed_);
  MeterOutcome m;
  if (served) {
    m.p_kw = load;
    m.q_kvar = house::reactiveKvar(params_, load, 0.0);
  }
  log_.push_back({t_k, served, load, m.p_kw});
  return m;
}

void PassiveHouse::writePrivateLog(const std::string& path) const {
  if (path.empty()) return;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  io::CsvWriter csv(path, {"time", "served", "load_kw", "meter_kw"});
  for (const auto& r : log_) {
    csv << formatClock(r.t_s) << r.served << r.load_kw << r.p_kw;
    csv.endRow();
  }
}

}  // namespace gei::agent
