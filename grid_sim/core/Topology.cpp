#include "grid_sim/core/Topology.h"

#include <stdexcept>

#include <numeric>

namespace gei::gridsim {

using scenario::SwitchType;

Topology::Topology(const scenario::Scenario& s)
    : s_(s), closed_(s.switches.size(), false), island_(s.blocks.size(), -1), tripped_(s.gfms.size(), false) {
  recompute();
}

void Topology::setTgAvailable(bool available) {
  tg_available_ = available;
  recompute();
}

std::vector<std::string> Topology::tripGfm(int g) {
  std::vector<std::string> opened;
  if (g < 0 || g >= static_cast<int>(tripped_.size())) return opened;
  tripped_[g] = true;
  recompute();
  for (size_t i = 0; i < s_.switches.size(); ++i) {
    const auto& w = s_.switches[i];
    if (!closed_[i] || blockEnergized(w.block_a) || blockEnergized(w.block_b)) continue;
    closed_[i] = false;
    opened.push_back(w.name);
  }
  return opened;
}

bool Topology::isSourceBlock(int b) const {
  for (std::size_t g = 0; g < s_.gfms.size(); ++g)
    if (s_.gfms[g].block == b && !tripped_[g]) return true;
  return tg_available_ && b == s_.tg.block;
}

bool Topology::joinsTwoIslands(int i) const {
  if (i < 0 || i >= static_cast<int>(s_.switches.size()) || closed_[i]) return false;
  const auto& w = s_.switches[i];
  return blockEnergized(w.block_a) && blockEnergized(w.block_b) && island_[w.block_a] != island_[w.block_b];
}

int Topology::switchIndex(const std::string& name) const {
  for (size_t i = 0; i < s_.switches.size(); ++i)
    if (s_.switches[i].name == name) return static_cast<int>(i);
  return -1;
}

bool Topology::tgConnected() const {
  return tg_available_ && s_.tg.block >= 0 && blockEnergized(s_.tg.block) && [&] {
    for (size_t i = 0; i < s_.switches.size(); ++i) {
      const auto& w = s_.switches[i];
      if (closed_[i] && (w.block_a == s_.tg.block || w.block_b == s_.tg.block)) return true;
    }
    return false;
  }();
}

std::vector<Refusal> Topology::closeSwitches(const std::vector<std::string>& names,
                                             const SyncCheck& sync_check) {
  std::vector<Refusal> refused;
  for (const auto& name : names) {
    const int i = switchIndex(name);
    if (i < 0) {
      refused.push_back({name, "unknown switch"});
      continue;
    }
    if (closed_[i]) continue;  // already closed: nothing to do
    const auto& w = s_.switches[i];
    const bool a = blockEnergized(w.block_a), b = blockEnergized(w.block_b);
    const bool touches_tg = w.block_a == s_.tg.block || w.block_b == s_.tg.block;
    if (touches_tg && !tg_available_) {
      refused.push_back({name, "the transmission grid is not available"});
      continue;
    }
    if (w.type == SwitchType::kEsw && a && b) {
      refused.push_back({name, "ESW closing onto two energized sides"});
      continue;
    }
    if (!a && !b) {
      refused.push_back({name, "block energized without a source (both sides de-energized)"});
      continue;
    }
    if (a && b && island_[w.block_a] != island_[w.block_b] && sync_check) {
      if (auto why = sync_check(i); !why.empty()) {
        refused.push_back({name, why});
        continue;
      }
    }
    closed_[i] = true;
    recompute();
  }
  return refused;
}

std::vector<Refusal> Topology::pickUp(const std::vector<int>& house_ids) {
  std::vector<Refusal> refused;
  for (int id : house_ids) {
    const auto* h = s_.house(id);
    if (h == nullptr) {
      refused.push_back({"house " + std::to_string(id), "unknown house"});
    } else if (!blockEnergized(h->block)) {
      refused.push_back({"house " + std::to_string(id), "its block is not energized"});
    } else {
      served_.insert(id);
    }
  }
  return refused;
}

void Topology::recompute() {
  const int n = static_cast<int>(s_.blocks.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
  for (size_t i = 0; i < s_.switches.size(); ++i) {
    if (!closed_[i]) continue;
    const auto& w = s_.switches[i];
    // A tie to an unavailable TG carries nothing.
    const bool touches_tg = w.block_a == s_.tg.block || w.block_b == s_.tg.block;
    if (touches_tg && !tg_available_) continue;
    parent[find(w.block_a)] = find(w.block_b);
  }
  // Islands are numbered by their lowest block index, so numbering is deterministic.
  std::vector<int> root_island(n, -1);
  for (int b = 0; b < n; ++b)
    if (isSourceBlock(b)) root_island[find(b)] = 0;
  int next = 0;
  std::vector<int> label(n, -1);
  for (int b = 0; b < n; ++b) {
    const int r = find(b);
    if (root_island[r] < 0) {
      island_[b] = -1;
      continue;
    }
    if (label[r] < 0) label[r] = next++;
    island_[b] = label[r];
  }
  // A house in a dead block is no longer served (only a trip takes a block down).
  for (auto it = served_.begin(); it != served_.end();) {
    const auto* h = s_.house(*it);
    it = h != nullptr && island_[h->block] < 0 ? served_.erase(it) : std::next(it);
  }
}

void Topology::setState(const State& st) {
  if (st.closed.size() != closed_.size() || st.tripped.size() != tripped_.size())
    throw std::invalid_argument("topology state: " + std::to_string(st.closed.size()) + " switches and " +
                                std::to_string(st.tripped.size()) + " GFMs, the scenario has " +
                                std::to_string(closed_.size()) + " and " + std::to_string(tripped_.size()));
  closed_ = st.closed;
  tripped_ = st.tripped;
  served_ = st.served;
  tg_available_ = st.tg_available;
  recompute();
}

}  // namespace gei::gridsim
