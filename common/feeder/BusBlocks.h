#pragma once
// Bus blocks: the pieces the feeder falls into when every listed switch is
// open. Lines that are disabled (e.g. a normally open tie) join nothing;
// transformers and regulators join their two buses.
#include <string>
#include <utility>
#include <vector>

#include "common/feeder/FeederModel.h"

namespace gei::feeder {

struct BusBlock {
  std::string label;                   // empty until labelBlocks names it
  std::vector<std::string> buses;      // sorted
  std::vector<std::string> switches;   // listed switches with an end in this block, sorted
  std::vector<std::string> load_buses; // buses with an enabled load (one house each), sorted
};

struct BlockPartition {
  std::vector<BusBlock> blocks;
  std::vector<int> block_of_bus;  // by FeederModel bus index
  int blockOf(const FeederModel& m, const std::string& bus) const;  // -1 if unknown bus
};

// Throws InputError if a switch name is not a line of the feeder.
BlockPartition computeBusBlocks(const FeederModel& m, const std::vector<std::string>& switch_names);

// Gives each block the label of the first (label, member buses) entry that
// shares a bus with it; throws InputError if one label matches two blocks or a
// member bus does not exist. Unmatched blocks keep an empty label.
void labelBlocks(const FeederModel& m, BlockPartition& p,
                 const std::vector<std::pair<std::string, std::vector<std::string>>>& labels);

}  // namespace gei::feeder
