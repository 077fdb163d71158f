# Unicast discovery of a secured run (sourced by run_scenario.sh and multinode.sh).
#
# No Discovery Server (Fast DDS 2.9's aborts secured), no multicast: every participant has
# a fixed RTPS participant id, which fixes its ports, and announces itself to the peers it
# is given. Fast DDS 2.9 ignores a handshake from a participant it has not discovered
# (eProsima/Fast-DDS#5071), so both sides of every pair announce themselves to each other.
#   grid_sim (id 0) and the utility (id 1): to each other and to id 119 on the hubs'
#     address, an observer's (a dashboard's), so that one started before the run is
#     discovered at once, not at its next periodic announcement;
#   group g of up to GEI_DDS_HOUSES_PER_GROUP houses (default 10): grid_sim's participant
#     for it (id 2+2g) and the utility's (id 3+2g), on the hubs' address, to the group's
#     houses and to each other (common/dds/HouseParticipants.h);
#   a house: to its group's two; ids from 2 on its own address (after the hubs' ids on
#     the hubs' address).
# Houses never discover each other, and each hears the endpoints of a few houses only.
#
#   unicast_layout DOMAIN HUB_ADDRESS HOUSE=ADDRESS...   (houses in scenario order)
# sets layout_id[NAME], layout_peers[NAME] (GEI_DDS_PARTICIPANT_ID, GEI_DDS_PEERS) and
# layout_groups[grid_sim|utility] (GEI_DDS_GROUPS) for NAME grid_sim, utility, house_ID.
# Returns 2 with a message when the ids run out (at most 119 per address and domain).
unicast_layout() {
  local domain="$1" hub="$2"; shift 2
  local per="${GEI_DDS_HOUSES_PER_GROUP:-10}"
  [[ "$per" =~ ^[1-9][0-9]*$ ]] || { echo "GEI_DDS_HOUSES_PER_GROUP='$per': expected a positive integer" >&2; return 2; }
  local groups=$(( ($# + per - 1) / per )) first i=0 g h addr id entry
  # Participant id i listens on port0 + 2 i (arithmetic, not a function: a $(...) per
  # house forks the shell, which at 340 houses cost seconds of start-up).
  local port0=$(( 7400 + 250 * domain + 10 ))
  # The fixed ports must lie outside the ephemeral range, where any socket may take them
  # first (Fast DDS then listens elsewhere and some pairs never match).
  local lo hi
  if read -r lo hi < /proc/sys/net/ipv4/ip_local_port_range 2>/dev/null &&
     (( port0 + 2 * 119 + 1 >= lo && port0 <= hi )); then
    echo "domain $domain: unicast discovery listens on ports $port0-$(( port0 + 2 * 119 + 1 )), inside this machine's ephemeral port range $lo-$hi (net.ipv4.ip_local_port_range): use a domain id from 0 to $(( (lo - 7650) / 250 ))" >&2
    return 2
  fi
  declare -gA layout_id=() layout_peers=() layout_groups=()
  layout_id[grid_sim]=0; layout_peers[grid_sim]="$hub:$(( port0 + 2 )),$hub:$(( port0 + 2 * 119 ))"
  layout_id[utility]=1; layout_peers[utility]="$hub:$port0,$hub:$(( port0 + 2 * 119 ))"
  local -A next_id=()
  local -a members=() member_peers=()
  for entry in "$@"; do
    h="${entry%%=*}"; addr="${entry#*=}"
    [[ "$addr" == "$hub" ]] && first=$(( 2 + 2 * groups )) || first=2
    id=${next_id[$addr]:-$first}; next_id[$addr]=$(( id + 1 ))
    (( id <= 118 )) || { echo "more than $(( 118 - first + 1 )) houses on $addr: RTPS participant ids run out (id 119 is the dashboard's; use more nodes or a larger GEI_DDS_HOUSES_PER_GROUP)" >&2; return 2; }
    g=$(( i / per ))
    layout_id[house_$h]=$id
    layout_peers[house_$h]="$hub:$(( port0 + 2 * (2 + 2 * g) )),$hub:$(( port0 + 2 * (3 + 2 * g) ))"
    members[g]+="${members[g]:+,}$h"
    member_peers[g]+="${member_peers[g]:+,}$addr:$(( port0 + 2 * id ))"
    i=$(( i + 1 ))
  done
  for (( g = 0; g < groups; g++ )); do
    layout_groups[grid_sim]+="${layout_groups[grid_sim]:+;}$(( 2 + 2 * g ))/${members[g]}/${member_peers[g]},$hub:$(( port0 + 2 * (3 + 2 * g) ))"
    layout_groups[utility]+="${layout_groups[utility]:+;}$(( 3 + 2 * g ))/${members[g]}/${member_peers[g]},$hub:$(( port0 + 2 * (2 + 2 * g) ))"
  done
}
