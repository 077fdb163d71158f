#pragma once
// grid_sim's checkpoint after each recorded step (OUT/grid_sim.state): the topology, the
// physics' carried state, the run's running figures and the summary so far, so that
// `grid_sim run --resume` goes on at the next step as if it had never stopped. CBOR (not
// text JSON) so that every double, NaN and infinity included, comes back bit for bit.
#include <nlohmann/json.hpp>

#include <string>

#include "grid_sim/app/RunState.h"
#include "grid_sim/core/Topology.h"
#include "grid_sim/physics/FeederPhysics.h"

namespace gei::gridsim {

struct GridSimCheckpoint {
  RunState run;
  Topology::State topology;
  physics::FeederPhysics::State physics;
  nlohmann::json summary;  // RunSummary::state()
};

// Replaces the file by rename; throws gei::InputError naming it when it cannot be written.
void saveCheckpoint(const std::string& path, const GridSimCheckpoint& c);
// Throws gei::InputError naming the file and what is wrong with it.
GridSimCheckpoint loadCheckpoint(const std::string& path);

}  // namespace gei::gridsim
