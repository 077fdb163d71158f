#pragma once
// A house without GEI: a plain load. It reports its forecast load as a degenerate range
// [load, load] and draws its actual load whenever it is energized.
#include <cstdint>

#include "gei_agent/agent/HouseBehaviour.h"
#include "common/profiles/DayProfiles.h"
#include "gei_agent/house/HouseParams.h"

namespace gei::agent {

class PassiveHouse : public HouseBehaviour {
 public:
  PassiveHouse(house::HouseParams params, profiles::DayProfiles profiles, std::uint64_t seed);
  bool hasGei() const override { return false; }
  state::FlexRange estimateRange(SimSeconds t_k, int dt_s, int horizon) override;
  MeterOutcome operate(SimSeconds t_k, int dt_s, bool served,
                       const std::vector<double>* dispatch_kw) override;
  std::string logHeader() const override { return "time,served,load_kw,meter_kw"; }
  std::string lastLogLine() const override { return last_line_; }
  // A plain load has no state between steps: the checkpoint only names the house.
  void saveCheckpoint(io::CheckpointWriter& w) const override;
  void restoreCheckpoint(const io::CheckpointReader& r) override;

 private:
  house::HouseParams params_;
  profiles::DayProfiles profiles_;
  std::uint64_t seed_;
  std::string last_line_;
};

}  // namespace gei::agent
