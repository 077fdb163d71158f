#pragma once
// The MILP's network from the feeder libraries: buses, branches and their
// LinDist3Flow matrices from gei_lindist, blocks from gei_feeder's partition.
// The caller fills the state (switch closed_now, block energized_now/island_now).
#include <string>
#include <utility>
#include <vector>

#include "common/feeder/BusBlocks.h"
#include "utility_controller/lindist/LinDistModel.h"
#include "utility_controller/milp/BlackStartInput.h"

namespace gei::milp {

struct FeederRoles {
  std::vector<std::pair<std::string, SwitchKind>> switches;  // line name (e.g. "s7") and kind
  std::vector<std::string> gfm_buses;                          // e.g. "51r", "89r"
  std::string tg_bus;                                          // e.g. "sourcebus"
  double default_rating_kva = 1000.0;                          // per phase, for lines without norm_amps
};

// Throws gei::InputError for a switch or bus name the feeder lacks. Block names
// are the partition's labels ("block<i>" when unlabelled); disabled branches
// (normally open ties) are left out; transformers and regulators become lines
// with v_ratio and no impedance; every line's impedance base is its from-bus's.
Network networkFromLinDist(const lindist::LinDistModel& ld, const feeder::BlockPartition& blocks,
                           const FeederRoles& roles, double base_kva = 1000.0);

}  // namespace gei::milp
