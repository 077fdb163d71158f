#pragma once
// Switch states, which bus blocks are energized and how they group into islands, and
// which houses are connected. Topology only: the electrical solution is elsewhere.
//
// A block is energized when its island (blocks joined by closed switches) holds a
// source: a GFM's block (the GFMs black-start at the run start) or the TG's block while
// the TG is available.
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "common/scenario/Scenario.h"

namespace gei::gridsim {

struct Refusal {
  std::string subject;  // switch name or "house 38"
  std::string reason;
};

class Topology {
 public:
  explicit Topology(const scenario::Scenario& s);

  // An extra safety check for closing an SSW between two energized islands (the
  // synchronism check); returns an empty string when safe, else the reason.
  using SyncCheck = std::function<std::string(int switch_index)>;

  void setTgAvailable(bool available);
  // GFM g leaves service for good (its battery reached its floor): its block is a source
  // no more, so its island goes dark unless another source feeds it, and the houses of
  // every dead block are unserved. The switches of a dark island open (sectionalizers
  // open on loss of voltage), so that its blocks are picked up again one ESW at a time
  // (and a plan never finds closed switches between dead blocks); returns their names.
  std::vector<std::string> tripGfm(int g);
  bool gfmTripped(int g) const { return tripped_[g]; }
  // Applies close commands in the given order through the interlocks; returns refusals.
  std::vector<Refusal> closeSwitches(const std::vector<std::string>& names,
                                     const SyncCheck& sync_check = {});
  // Connects houses (smart-meter remote connect); only inside energized blocks.
  std::vector<Refusal> pickUp(const std::vector<int>& house_ids);

  // Whether closing switch i now would join two different energized islands (the
  // close a synchronizer must time).
  bool joinsTwoIslands(int i) const;
  int switchIndex(const std::string& name) const;  // -1 when unknown
  bool switchClosed(int i) const { return closed_[i]; }
  bool blockEnergized(int b) const { return island_[b] >= 0; }
  int island(int b) const { return island_[b]; }  // -1 when de-energized
  int islandOfGfm(int g) const { return island_[s_.gfms[g].block]; }
  bool tgAvailable() const { return tg_available_; }
  // The feeder is tied to an available TG through a closed switch.
  bool tgConnected() const;
  bool houseServed(int id) const { return served_.count(id) > 0; }

  // What a resumed grid_sim restores: islands follow from it.
  struct State {
    std::vector<bool> closed, tripped;
    std::set<int> served;
    bool tg_available = false;
  };
  State state() const { return {closed_, tripped_, served_, tg_available_}; }
  // Throws std::invalid_argument when the sizes are not the scenario's.
  void setState(const State& st);
  std::vector<int> servedHouses() const { return {served_.begin(), served_.end()}; }
  const scenario::Scenario& scenario() const { return s_; }

 private:
  void recompute();
  bool isSourceBlock(int b) const;

  const scenario::Scenario& s_;
  std::vector<bool> closed_;
  std::vector<int> island_;
  std::set<int> served_;
  std::vector<bool> tripped_;  // per GFM
  bool tg_available_ = false;
};

}  // namespace gei::gridsim
