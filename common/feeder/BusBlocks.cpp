#include "common/feeder/BusBlocks.h"

#include <algorithm>
#include <cctype>
#include <numeric>
#include <set>

#include "common/core/Error.h"

namespace gei::feeder {
namespace {
int root(std::vector<int>& parent, int i) {
  while (parent[static_cast<size_t>(i)] != i) {
    parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
    i = parent[static_cast<size_t>(i)];
  }
  return i;
}
}  // namespace

int BlockPartition::blockOf(const FeederModel& m, const std::string& bus) const {
  int i = m.busIndex(bus);
  return i < 0 ? -1 : block_of_bus[static_cast<size_t>(i)];
}

BlockPartition computeBusBlocks(const FeederModel& m, const std::vector<std::string>& switch_names) {
  std::set<int> switches;
  for (const auto& s : switch_names) {
    int i = m.lineIndex(s);
    if (i < 0) throw InputError("bus blocks: feeder " + m.name + " has no switch line '" + s + "'");
    switches.insert(i);
  }
  std::vector<int> parent(m.buses.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto join = [&](const std::string& a, const std::string& b) {
    int ra = root(parent, m.busIndex(a)), rb = root(parent, m.busIndex(b));
    if (ra != rb) parent[static_cast<size_t>(ra)] = rb;
  };
  for (size_t i = 0; i < m.lines.size(); ++i)
    if (m.lines[i].enabled && !switches.count(static_cast<int>(i))) join(m.lines[i].bus1, m.lines[i].bus2);
  for (const auto& t : m.transformers)
    if (t.enabled) join(t.windings[0].bus, t.windings[1].bus);

  BlockPartition p;
  p.block_of_bus.assign(m.buses.size(), -1);
  std::vector<int> block_of_root(m.buses.size(), -1);
  for (size_t i = 0; i < m.buses.size(); ++i) {
    int r = root(parent, static_cast<int>(i));
    if (block_of_root[static_cast<size_t>(r)] < 0) {
      block_of_root[static_cast<size_t>(r)] = static_cast<int>(p.blocks.size());
      p.blocks.emplace_back();
    }
    int b = block_of_root[static_cast<size_t>(r)];
    p.block_of_bus[i] = b;
    p.blocks[static_cast<size_t>(b)].buses.push_back(m.buses[i].name);
  }
  for (int s : switches) {
    const Line& l = m.lines[static_cast<size_t>(s)];
    for (const auto& bus : {l.bus1, l.bus2}) {
      auto& sw = p.blocks[static_cast<size_t>(p.blockOf(m, bus))].switches;
      if (std::find(sw.begin(), sw.end(), l.name) == sw.end()) sw.push_back(l.name);
    }
  }
  for (const auto& ld : m.loads) {
    if (!ld.enabled) continue;
    auto& lb = p.blocks[static_cast<size_t>(p.blockOf(m, ld.bus))].load_buses;
    if (std::find(lb.begin(), lb.end(), ld.bus) == lb.end()) lb.push_back(ld.bus);
  }
  // Natural order: digit runs compare as numbers ("s9" < "s10", "9" < "9r" < "10").
  auto natural = [](const std::string& a, const std::string& b) {
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
      bool da = std::isdigit(static_cast<unsigned char>(a[i])), db = std::isdigit(static_cast<unsigned char>(b[j]));
      if (da && db) {
        long na = 0, nb = 0;
        while (i < a.size() && std::isdigit(static_cast<unsigned char>(a[i]))) na = na * 10 + (a[i++] - '0');
        while (j < b.size() && std::isdigit(static_cast<unsigned char>(b[j]))) nb = nb * 10 + (b[j++] - '0');
        if (na != nb) return na < nb;
      } else {
        if (a[i] != b[j]) return a[i] < b[j];
        ++i, ++j;
      }
    }
    return a.size() - i < b.size() - j;
  };
  for (auto& b : p.blocks) {
    std::sort(b.buses.begin(), b.buses.end(), natural);
    std::sort(b.switches.begin(), b.switches.end(), natural);
    std::sort(b.load_buses.begin(), b.load_buses.end(), natural);
  }
  return p;
}

void labelBlocks(const FeederModel& m, BlockPartition& p,
                 const std::vector<std::pair<std::string, std::vector<std::string>>>& labels) {
  for (const auto& [label, members] : labels) {
    int found = -1;
    for (const auto& bus : members) {
      int b = p.blockOf(m, bus);
      if (b < 0) throw InputError("block " + label + ": no bus '" + bus + "' in feeder " + m.name);
      if (found >= 0 && found != b)
        throw InputError("block " + label + ": buses '" + members.front() + "' and '" + bus +
                         "' lie in different blocks");
      found = b;
    }
    if (found < 0) continue;
    auto& blk = p.blocks[static_cast<size_t>(found)];
    if (!blk.label.empty() && blk.label != label)
      throw InputError("blocks " + blk.label + " and " + label + " are the same block");
    blk.label = label;
  }
}

}  // namespace gei::feeder
