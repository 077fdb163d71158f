#include "gei_agent/agent/PassiveHouse.h"

#include "common/core/Error.h"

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
  last_line_ = formatClock(t_k) + "," + (served ? "1" : "0") + "," + io::formatNumber(load) + "," + io::formatNumber(m.p_kw);
  return m;
}

void PassiveHouse::saveCheckpoint(io::CheckpointWriter& w) const {
  w.put("house.id", params_.house_id);
  w.put("house.seed", static_cast<long long>(seed_));
}

void PassiveHouse::restoreCheckpoint(const io::CheckpointReader& r) {
  if (r.integer("house.id") != params_.house_id || r.integer("house.seed") != static_cast<long long>(seed_))
    throw InputError(r.origin() + ": not the checkpoint of house " + std::to_string(params_.house_id) + " seed " +
                     std::to_string(seed_));
}

}  // namespace gei::agent
