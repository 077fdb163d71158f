#pragma once
// The participants through which a hub (grid_sim, the utility) talks to the houses.
//
// By default that is the hub's one participant. With unicast discovery (DDS Security) the
// launch scripts split the houses into groups (GEI_DDS_GROUPS) and the hub makes one more
// participant per group, announced only to that group's houses and to the other hub's
// participant of the group: a house then discovers two hub participants that carry a few
// houses' endpoints, not every house's. Simple discovery sends each discovered participant
// every endpoint of the sender, so one hub participant for 85 houses sent each house ~600
// endpoint announcements (85 houses: 44 s to match plain, never secured); per group of 10
// it sends ~70.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/Participant.h"

namespace gei::dds {

// One group of houses: the hub's participant for them (its RTPS id, the peers it announces
// itself to) and the houses whose topics it carries.
struct HouseGroup {
  int participant_id = -1;
  std::vector<int> houses;
  std::vector<std::string> peers;  // "address:port"
};

// Parses GEI_DDS_GROUPS: groups separated by ';', each "ID/HOUSE,HOUSE,.../PEER,PEER,..."
// with PEER "address:port". Throws std::runtime_error naming the part that is wrong.
std::vector<HouseGroup> parseHouseGroups(const std::string& text);

// Which participant carries a house's topics.
using ParticipantOfHouse = std::function<Participant&(int house_id)>;

class HouseParticipants {
 public:
  // `main` carries every house's topics unless GEI_DDS_GROUPS is set (or `groups` given),
  // in which case every house of `house_ids` must be in exactly one group. `base` gives the
  // domain, name, QoS file and identity of the group participants ("<name>.g<i>").
  HouseParticipants(Participant& main, const ParticipantOptions& base, const std::vector<int>& house_ids,
                    std::vector<HouseGroup> groups = {});
  HouseParticipants(const HouseParticipants&) = delete;
  HouseParticipants& operator=(const HouseParticipants&) = delete;

  Participant& of(int house_id);
  ParticipantOfHouse ofHouse() {
    return [this](int id) -> Participant& { return of(id); };
  }
  // Every participant that carries house topics (the main one alone when not grouped).
  std::vector<Participant*> all();
  // The index of a house's participant in all().
  int indexOf(int house_id) const;

 private:
  Participant& main_;
  std::vector<std::unique_ptr<Participant>> groups_;
  std::map<int, int> group_of_;  // house id -> index in groups_
};

}  // namespace gei::dds
