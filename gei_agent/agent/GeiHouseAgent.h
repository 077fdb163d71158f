#pragma once
// A house with GEI in the agent process: the predictive model of gei_agent/house behind
// the HouseBehaviour interface.
#include "gei_agent/agent/HouseBehaviour.h"
#include "gei_agent/house/GeiHouse.h"

namespace gei::agent {

class GeiHouseAgent : public HouseBehaviour {
 public:
  explicit GeiHouseAgent(house::GeiHouse house) : house_(std::move(house)) {}
  bool hasGei() const override { return true; }
  state::FlexRange estimateRange(SimSeconds t_k, int dt_s, int horizon) override;
  MeterOutcome operate(SimSeconds t_k, int dt_s, bool served,
                       const std::vector<double>* dispatch_kw) override;
  std::string logHeader() const override { return house::houseLogCsvHeader(); }
  std::string lastLogLine() const override;
  void saveCheckpoint(io::CheckpointWriter& w) const override { house_.saveCheckpoint(w); }
  void restoreCheckpoint(const io::CheckpointReader& r) override { house_.restoreCheckpoint(r); }

 private:
  house::GeiHouse house_;
};

}  // namespace gei::agent
