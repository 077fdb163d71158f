#include "common/scenario/Scenario.h"

#include <algorithm>

namespace gei::scenario {

int Scenario::blockIndex(const std::string& block_name) const {
  for (size_t i = 0; i < blocks.size(); ++i)
    if (blocks[i].name == block_name) return static_cast<int>(i);
  return -1;
}

int Scenario::blockOfBus(const std::string& bus) const {
  for (size_t i = 0; i < blocks.size(); ++i) {
    const auto& b = blocks[i].buses;
    if (std::find(b.begin(), b.end(), bus) != b.end()) return static_cast<int>(i);
  }
  return -1;
}

const HouseSpec* Scenario::house(int id) const {
  for (const auto& h : houses)
    if (h.id == id) return &h;
  return nullptr;
}

std::vector<int> Scenario::houseIds() const {
  std::vector<int> ids;
  for (const auto& h : houses) ids.push_back(h.id);
  return ids;
}

}  // namespace gei::scenario
