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
  void writePrivateLog(const std::string& path) const override;

 private:
  house::GeiHouse house_;
};

}  // namespace gei::agent
