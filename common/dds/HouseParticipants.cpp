#include "common/dds/HouseParticipants.h"

#include "common/core/WholeInt.h"

#include <cstdlib>
#include <set>
#include <stdexcept>

namespace gei::dds {

namespace {
std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t at = text.find(sep, start);
    out.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return out;
    start = at + 1;
  }
}

int parseInt(const std::string& text, const std::string& what) {
  if (const auto v = wholeInt(text)) return *v;
  throw std::runtime_error("GEI_DDS_GROUPS: " + what + " '" + text + "' is not an integer");
}
}  // namespace

std::vector<HouseGroup> parseHouseGroups(const std::string& text) {
  std::vector<HouseGroup> groups;
  for (const auto& part : split(text, ';')) {
    if (part.empty()) continue;
    const auto fields = split(part, '/');
    if (fields.size() != 3)
      throw std::runtime_error("GEI_DDS_GROUPS: group '" + part + "' expected ID/HOUSE,HOUSE.../ADDRESS:PORT,...");
    HouseGroup g;
    g.participant_id = parseInt(fields[0], "participant id");
    for (const auto& h : split(fields[1], ','))
      if (!h.empty()) g.houses.push_back(parseInt(h, "house id"));
    for (const auto& p : split(fields[2], ','))
      if (!p.empty()) g.peers.push_back(p);
    if (g.houses.empty()) throw std::runtime_error("GEI_DDS_GROUPS: group '" + part + "' names no house");
    if (g.peers.empty()) throw std::runtime_error("GEI_DDS_GROUPS: group '" + part + "' names no peer");
    groups.push_back(std::move(g));
  }
  return groups;
}

HouseParticipants::HouseParticipants(Participant& main, const ParticipantOptions& base,
                                     const std::vector<int>& house_ids, std::vector<HouseGroup> groups)
    : main_(main) {
  if (groups.empty()) {
    const char* env = std::getenv("GEI_DDS_GROUPS");
    if (env == nullptr || *env == 0) return;
    groups = parseHouseGroups(env);
  }
  const std::set<int> known(house_ids.begin(), house_ids.end());
  for (const auto& g : groups) {
    const int index = static_cast<int>(groups_.size());
    for (int h : g.houses) {
      if (!known.count(h)) throw std::runtime_error("GEI_DDS_GROUPS: house " + std::to_string(h) + " is not in the scenario");
      if (!group_of_.emplace(h, index).second)
        throw std::runtime_error("GEI_DDS_GROUPS: house " + std::to_string(h) + " is in two groups");
    }
    ParticipantOptions o = base;
    o.name = base.name + ".g" + std::to_string(index);
    // The hub's own identity (its certificate and permissions), not one per group.
    const char* identity = std::getenv("GEI_SECURITY_IDENTITY");
    o.identity = !base.identity.empty() ? base.identity : identity != nullptr && *identity != 0 ? identity : base.name;
    o.peers = g.peers;
    o.participant_id = g.participant_id;
    groups_.push_back(std::make_unique<Participant>(o));
  }
  for (int h : house_ids)
    if (!group_of_.count(h)) throw std::runtime_error("GEI_DDS_GROUPS: house " + std::to_string(h) + " is in no group");
}

Participant& HouseParticipants::of(int house_id) {
  const auto it = group_of_.find(house_id);
  return it == group_of_.end() ? main_ : *groups_[it->second];
}

std::vector<Participant*> HouseParticipants::all() {
  if (groups_.empty()) return {&main_};
  std::vector<Participant*> out;
  for (auto& g : groups_) out.push_back(g.get());
  return out;
}

int HouseParticipants::indexOf(int house_id) const {
  const auto it = group_of_.find(house_id);
  return it == group_of_.end() ? 0 : it->second;
}

}  // namespace gei::dds
