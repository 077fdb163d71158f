#pragma once
// What the agent process asks of a house, whatever its kind: a range to publish and an
// operation for the step. A house without GEI is a PassiveHouse; a GEI house wraps the
// predictive model of gei_agent/house.
#include <string>
#include <vector>

#include "common/core/SimTime.h"
#include "common/io/Checkpoint.h"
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
  // The private log (never sent over DDS): its CSV header, and the row of the step just
  // operated, which the agent appends to the house's file.
  virtual std::string logHeader() const = 0;
  virtual std::string lastLogLine() const = 0;
  // Everything a later step depends on, so that a restarted agent goes on as if it had
  // never stopped; restore throws gei::InputError for a checkpoint that is not this house's.
  virtual void saveCheckpoint(io::CheckpointWriter& w) const = 0;
  virtual void restoreCheckpoint(const io::CheckpointReader& r) = 0;
};

}  // namespace gei::agent
