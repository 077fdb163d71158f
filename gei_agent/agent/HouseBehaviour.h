#pragma once
// What the agent process asks of a house, whatever its kind: a range to publish and an
// operation for the step. A house without GEI is a PassiveHouse; a GEI house wraps the
// predictive model of gei_agent/house.
#include <string>
#include <vector>

#include "common/core/SimTime.h"
#include "common/state/GridSnapshot.h"

namespace gei::agent {

struct MeterOutcome {
  double p_kw = 0;
  double q_kvar = 0;
  std::string note;  // e.g. why a dispatch was rejected or a solve fell back
};

class HouseBehaviour {
 public:
  virtual ~HouseBehaviour() = default;
  virtual bool hasGei() const = 0;
  // Net kW range for intervals 1..horizon starting at t_k.
  virtual state::FlexRange estimateRange(SimSeconds t_k, int dt_s, int horizon) = 0;
  // Operates interval 1 (served: energized by the grid; dispatch: the utility's p_ref, or
  // nullptr when none) and returns what the meter measures.
  virtual MeterOutcome operate(SimSeconds t_k, int dt_s, bool served,
                               const std::vector<double>* dispatch_kw) = 0;
  // Writes the house's private log (never sent over DDS); no-op when empty.
  virtual void writePrivateLog(const std::string& path) const = 0;
};

}  // namespace gei::agent
