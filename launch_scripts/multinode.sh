#!/usr/bin/env bash
# Runs one scenario over N nodes on this machine, each node its own network namespace.
#   launch_scripts/multinode.sh SCENARIO --nodes N --out DIR [options]
# Node 0 runs the Discovery Server, grid_sim and the utility; the houses are spread over
# nodes 1..N-1. The nodes' links (veth) meet at a bridge in a namespace of its own, so
# the machine's own interfaces and routes are untouched; every participant binds its
# node's address only (UDPv4, no shared memory), so what a node says crosses its link.
# Options:
#   --nodes N                 2 or more (default 3)
#   --node-map FILE           lines "HOUSE_ID NODE" (1..N-1); houses not listed are spread
#                             evenly (default: all spread evenly in the scenario's order)
#   --controller greedy|mpc   override the scenario's controller
#   --bin DIR                 where the executables are (default build/bin)
#   --utility-opt OPT         passed on to utility_controller run (repeatable)
#   --secure                  DDS Security as run_scenario.sh --secure (files in DIR/security,
#                             each house's key also copied to its node's folder); unicast
#                             discovery between the hubs and the houses, no Discovery Server
#   --discovery server|unicast   the Discovery Server on node 0 (default), or the unicast
#                             discovery of --secure without security (launch_scripts/lib/
#                             unicast_layout.sh: the hubs carry the houses on one participant
#                             per group of 10)
#   --subnet A.B.C            the /24 for the nodes (default: the first of 10.213.0 ..
#                             10.250.0 that this machine neither routes nor uses)
#   --cut-node n --cut-at-step K [--cut-steps M]
#                             take node n's link down when step K begins and up again
#                             M steps later (default 1; 0 = never)
#   --loss-node n --loss-pct P   drop P % of the packets node n sends (nftables numgen)
#   --rate-node n --rate-kbit R  cap what node n sends at R kbit/s (tc tbf, 200 ms queue);
#                             the kernel has no netem, so there is no fixed delay
#   --kill WHO --kill-at-step K [--kill-phase P] [--restart-after S]   (repeatable)
#   --restart-failed [N]      as run_scenario.sh (WHO: house_<id>, utility, grid_sim); a
#                             restarted process runs again on its own node, from its files
# Results land in DIR as with run_scenario.sh (node 0's logs in DIR/logs); node n's files
# (its houses' logs and private logs) in DIR/nodes/<n>/. Namespaces, links and processes
# are removed on exit, Ctrl-C and failure. Needs root and network namespaces (exit 2).
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { awk 'NR > 1 && /^#/ { print; next } NR > 1 { exit }' "$0"; }  # the header comment
die() { echo "multinode.sh: $*" >&2; exit 2; }
fault_die() { die "$1"; }
source "$root/launch_scripts/lib/process_faults.sh"
source "$root/launch_scripts/lib/spawner.sh"
[[ $# -ge 1 ]] || { usage; exit 2; }
case "$1" in -h|--help) usage; exit 0 ;; esac
[[ "$1" != -* ]] || { echo "multinode.sh: unknown option '$1' (the SCENARIO file comes first)" >&2; usage >&2; exit 2; }
scenario="$1"; shift
nodes=3; out=""; node_map=""; controller=""; bin="$root/build/bin"; utility_opts=(); subnet=""
cut_node=""; cut_at=""; cut_steps=1; loss_node=""; loss_pct=""; rate_node=""; rate_kbit=""; secure=0; discovery=""
need() { [[ $# -ge 2 && -n "$2" ]] || die "option $1 needs a value"; }
while [[ $# -gt 0 ]]; do
  fault_arg "$@"
  (( fault_used > 0 )) && { shift "$fault_used"; continue; }
  case "$1" in
    --nodes) need "$@"; nodes="$2"; shift 2 ;;
    --out) need "$@"; out="$2"; shift 2 ;;
    --node-map) need "$@"; node_map="$2"; shift 2 ;;
    --controller) need "$@"; controller="$2"; shift 2 ;;
    --bin) need "$@"; bin="$2"; shift 2 ;;
    --utility-opt) need "$@"; utility_opts+=("$2"); shift 2 ;;
    --secure) secure=1; shift ;;
    --discovery) need "$@"; discovery="$2"; shift 2 ;;
    --subnet) need "$@"; subnet="$2"; shift 2 ;;
    --cut-node) need "$@"; cut_node="$2"; shift 2 ;;
    --cut-at-step) need "$@"; cut_at="$2"; shift 2 ;;
    --cut-steps) need "$@"; cut_steps="$2"; shift 2 ;;
    --loss-node) need "$@"; loss_node="$2"; shift 2 ;;
    --loss-pct) need "$@"; loss_pct="$2"; shift 2 ;;
    --rate-node) need "$@"; rate_node="$2"; shift 2 ;;
    --rate-kbit) need "$@"; rate_kbit="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "multinode.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
is_uint() { [[ "$1" =~ ^[0-9]+$ ]]; }
[[ -n "$out" ]] || die "--out DIR is required"
[[ -f "$scenario" ]] || die "scenario file '$scenario' not found"
is_uint "$nodes" && (( nodes >= 2 && nodes <= 200 )) || die "--nodes expects an integer in 2..200, got '$nodes'"
[[ -z "$controller" || "$controller" == greedy || "$controller" == mpc ]] || die "--controller expects greedy or mpc, got '$controller'"
[[ -z "$discovery" || "$discovery" == server || "$discovery" == unicast ]] || die "--discovery expects server or unicast, got '$discovery'"
[[ $secure -eq 0 || "$discovery" != server ]] || die "--secure discovers by unicast (Fast DDS 2.9's Discovery Server aborts secured), not --discovery server"
(( secure == 1 )) && discovery=unicast || discovery="${discovery:-server}"
if [[ -n "$cut_node$cut_at" ]]; then
  is_uint "$cut_node" && (( cut_node < nodes )) || die "--cut-node expects a node in 0..$((nodes - 1)), got '$cut_node'"
  is_uint "$cut_at" || die "--cut-at-step expects a step number >= 0, got '$cut_at'"
  is_uint "$cut_steps" || die "--cut-steps expects an integer >= 0, got '$cut_steps'"
fi
if [[ -n "$loss_node$loss_pct" ]]; then
  is_uint "$loss_node" && (( loss_node < nodes )) || die "--loss-node expects a node in 0..$((nodes - 1)), got '$loss_node'"
  is_uint "$loss_pct" && (( loss_pct >= 1 && loss_pct <= 100 )) || die "--loss-pct expects an integer percentage 1..100, got '$loss_pct'"
  command -v nft > /dev/null || die "--loss-pct needs nftables' nft (apt-get install nftables; launch_scripts/setup.sh does)"
fi
if [[ -n "$rate_node$rate_kbit" ]]; then
  is_uint "$rate_node" && (( rate_node < nodes )) || die "--rate-node expects a node in 0..$((nodes - 1)), got '$rate_node'"
  is_uint "$rate_kbit" && (( rate_kbit >= 8 )) || die "--rate-kbit expects an integer rate >= 8 (kbit/s), got '$rate_kbit'"
  command -v tc > /dev/null || die "--rate-kbit needs iproute2's tc"
fi
fault_check 0
for exe in grid_sim utility_controller gei_agent; do
  [[ -x "$bin/$exe" ]] || die "$bin/$exe missing; run launch_scripts/setup.sh"
done
command -v fast-discovery-server > /dev/null || die "fast-discovery-server not found; run launch_scripts/setup.sh"
[[ $(id -u) -eq 0 ]] || die "network namespaces need root (ip netns); run as root, or use run_scenario.sh for one host"
command -v ip > /dev/null || die "the ip command (iproute2) is missing"

mkdir -p "$out/logs" || die "cannot make the output folder '$out'"
out="$(cd "$out" && pwd)"

# Names this run owns: namespaces gei<tag>-n<k> and gei<tag>-br, bridge br0 and links
# vb<k> inside the bridge namespace, eth0 inside each node.
tag=$(( $$ % 100000 ))
br_ns="gei${tag}-br"
ns_of() { echo "gei${tag}-n$1"; }
made_ns=()
declare -A pid_name=() pid_out=()
pids=()
watch_pids=()
links_made=0
cleanup() {
  local p ns k
  for p in "${watch_pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  sleep 1
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  spawner_close  # the spawner ends once its children are gone
  wait 2>/dev/null
  # What crossed each node's link (bridge side: rx is what the node sent).
  if (( links_made > 0 )) && [[ -d "$out/logs" ]]; then
    { echo "node,sent_bytes,sent_packets,received_bytes,received_packets"
      for (( k = 0; k < links_made; k++ )); do
        ip netns exec "$br_ns" sh -c "cd /sys/class/net/vb$k/statistics && echo $k,\$(cat rx_bytes),\$(cat rx_packets),\$(cat tx_bytes),\$(cat tx_packets)" 2>/dev/null
      done; } > "$out/logs/links.csv"
  fi
  links_made=0
  for ns in "${made_ns[@]}"; do ip netns del "$ns" 2>/dev/null; done
  made_ns=()
}
on_signal() { echo "multinode.sh: interrupted; stopping all processes and removing the namespaces" >&2; cleanup; exit 130; }
trap on_signal INT TERM
trap cleanup EXIT

# Namespaces may be refused (a container without CAP_SYS_ADMIN): say so, exit 2.
if ! ip netns add "$br_ns" 2> "/tmp/gei${tag}_netns.err"; then
  msg=$(cat "/tmp/gei${tag}_netns.err"); rm -f "/tmp/gei${tag}_netns.err"
  die "network namespaces are not available here ($msg)"
fi
rm -f "/tmp/gei${tag}_netns.err"
made_ns+=("$br_ns")

# The subnet: free means no address or route of this machine (or of another run's
# namespace) falls in it.
in_use() {
  local net="$1." ns
  ip -4 route show | grep -q "^${net}" && return 0
  ip -4 addr show | grep -q "inet ${net}" && return 0
  for ns in $(ip netns list | awk '{print $1}'); do
    ip -n "$ns" -4 addr show 2>/dev/null | grep -q "inet ${net}" && return 0
  done
  return 1
}
if [[ -n "$subnet" ]]; then
  [[ "$subnet" =~ ^(10|192\.168|172\.(1[6-9]|2[0-9]|3[01]))(\.[0-9]{1,3}){1,2}$ ]] && [[ $(tr -cd . <<< "$subnet" | wc -c) -eq 2 ]] ||
    die "--subnet expects the first three octets of a private /24 (e.g. 10.213.0), got '$subnet'"
  in_use "$subnet" && die "--subnet $subnet.0/24 is already routed or used on this machine"
else
  for b in $(seq 213 250); do in_use "10.$b.0" || { subnet="10.$b.0"; break; }; done
  [[ -n "$subnet" ]] || die "no free /24 in 10.213.0.0-10.250.0.0 on this machine; pass --subnet"
fi
# The same without a $(...) per house (each forks the shell: at 340 houses, seconds).
node_addr=(); for (( k = 0; k < nodes; k++ )); do node_addr[k]="$subnet.$(( k + 1 ))"; done

fail() { echo "multinode.sh: $*" >&2; exit 1; }
ip -n "$br_ns" link add br0 type bridge || fail "cannot make a bridge in $br_ns"
ip -n "$br_ns" link set br0 up
for k in $(seq 0 $((nodes - 1))); do
  ns=$(ns_of "$k")
  ip netns add "$ns" || fail "cannot make namespace $ns"
  made_ns+=("$ns")
  ip -n "$br_ns" link add "vb$k" type veth peer name eth0 netns "$ns" || fail "cannot make the link of node $k"
  ip -n "$br_ns" link set "vb$k" master br0 up
  links_made=$((k + 1))
  ip -n "$ns" addr add "${node_addr[k]}/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" link set lo up
done

houses=$("$bin/grid_sim" houses --scenario "$scenario") || exit 2
domain=$(( (tag % 80) + 20 ))
ds_port=$(( 11811 + domain ))
ds="${node_addr[0]}:$ds_port"

# House -> node: the map first, then the rest evenly over 1..N-1.
declare -A node_of=()
if [[ -n "$node_map" ]]; then
  [[ -f "$node_map" ]] || die "--node-map file '$node_map' not found"
  line_no=0
  while read -r hid hnode rest; do
    line_no=$((line_no + 1))
    [[ -z "$hid" || "$hid" == \#* ]] && continue
    [[ -z "${rest:-}" ]] && is_uint "$hid" && is_uint "${hnode:-x}" && (( hnode >= 1 && hnode < nodes )) ||
      die "$node_map line $line_no: expected 'HOUSE_ID NODE' with NODE in 1..$((nodes - 1)), got '$hid ${hnode:-} ${rest:-}'"
    grep -qw "$hid" <<< "$houses" || die "$node_map line $line_no: house $hid is not in the scenario"
    node_of[$hid]=$hnode
  done < "$node_map"
fi
i=0
for h in $houses; do
  [[ -n "${node_of[$h]:-}" ]] && continue
  node_of[$h]=$(( 1 + i % (nodes - 1) ))
  i=$((i + 1))
done
{ echo "house,node,address"; for h in $houses; do echo "$h,${node_of[$h]},${node_addr[${node_of[$h]}]}"; done; } > "$out/node_map.csv"

# Unicast discovery (always with --secure): fixed ports (launch_scripts/lib/unicast_layout.sh),
# the hubs' participants on node 0 and each house's on its node; houses are grouped node by
# node, so that a group's hub participants talk to one node.
if [[ $secure -eq 1 ]]; then
  "$root/launch_scripts/make_security.sh" "$scenario" "$out/security" --bin "$bin" > "$out/logs/make_security.out" 2>&1 ||
    { cat "$out/logs/make_security.out" >&2; exit 2; }
fi
if [[ "$discovery" == unicast ]]; then
  source "$root/launch_scripts/lib/unicast_layout.sh"
  entries=()
  for k in $(seq 1 $((nodes - 1))); do
    for h in $houses; do [[ "${node_of[$h]}" == "$k" ]] && entries+=("$h=${node_addr[k]}"); done
  done
  unicast_layout "$domain" "${node_addr[0]}" "${entries[@]}" || die "the unicast layout does not fit (see above)"
fi
start() {  # node, name, dir, command...  (a restart repeats them, with --resume)
  printf -v "cmd_of[$2]" '%q ' "$@"
  local k="$1" name="$2" dir="$3"; shift 3
  [[ -d "$dir/logs" ]] || mkdir -p "$dir/logs"
  local how=(GEI_DISCOVERY_SERVER="$ds")
  if [[ "$discovery" == unicast ]]; then
    how=(GEI_DDS_PEERS="${layout_peers[$name]}" GEI_DDS_PARTICIPANT_ID="${layout_id[$name]}"
         GEI_DDS_GROUPS="${layout_groups[$name]:-}")
  fi
  if [[ $secure -eq 1 ]]; then
    local sec="$out/security"
    if [[ "$name" == house_* ]]; then
      # The house's own identity on its node (the public files are there already).
      sec="$dir/security"
      cp -r "$out/security/$name" "$sec/"
    fi
    how+=(GEI_SECURITY_DIR="$sec")
  fi
  # nsenter joins the node's network namespace only and execs the command (its PID is
  # $!): cheaper than `ip netns exec` + env, which remount /sys and exec twice more.
  # A house binds its node's address; node 0's processes also talk to each other over its
  # loopback, so they name their address and bind none (the namespace holds only the two;
  # bound to both, each send to another node was tried on the loopback too: Participant.cpp).
  local nic=GEI_DDS_INTERFACE="${node_addr[k]}" pid
  [[ $k -eq 0 ]] && nic=GEI_DDS_ADDRESS="${node_addr[k]}"
  if [[ -n "$spawner_to" && "$1" == "$bin/gei_agent" ]]; then
    shift
    spawner_start "/run/netns/gei${tag}-n$k" "$dir/logs/$name.out" "${how[@]}" "$nic" -- "$@" ||
      fail "cannot start $name through the spawner"
    pid=$spawned_pid
  else
    ( export "${how[@]}" "$nic"
      exec nsenter --net="/run/netns/gei${tag}-n$k" "$@" ) > "$dir/logs/$name.out" 2>&1 &
    pid=$!
  fi
  pids+=($pid)
  pid_name[$pid]="$name"
  pid_out[$pid]="$dir/logs/$name.out"
}
if [[ $secure -eq 1 ]]; then
  # The CA and governance are public: copied to each house node once, before anything
  # starts, because a copy truncates the file a running sibling may be reading.
  for k in $(seq 1 $((nodes - 1))); do
    sec="$out/nodes/$k/security"; mkdir -p "$sec"; chmod 700 "$sec"
    cp "$out/security/ca.pem" "$out/security/governance.p7s" "$sec/"
  done
fi
ds_pid=""
if [[ "$discovery" == server ]]; then
  # The server binary itself (not the python wrapper), so that its PID is the process.
  ip netns exec "$(ns_of 0)" fast-discovery-server -i 0 -l "${node_addr[0]}" -p "$ds_port" -x "$root/data/dds/discovery_server.xml" > "$out/logs/discovery_server.out" 2>&1 &
  ds_pid=$!
  pids+=($ds_pid)
  pid_name[$ds_pid]=discovery_server
  sleep 0.5
fi
common=(--scenario "$scenario" --domain "$domain")
start 0 grid_sim "$out" "$bin/grid_sim" run "${common[@]}" --out "$out" $(crash_opt grid_sim)
gs_pid=${pids[-1]}
start 0 utility "$out" "$bin/utility_controller" run "${common[@]}" --out "$out" ${controller:+--controller "$controller"} "${utility_opts[@]}" $(crash_opt utility)
# The hubs make their participants and endpoints before the houses start: started together,
# 340 house processes took the CPU and grid_sim's own set-up took 12-25 s of the start-up.
ut_pid=${pids[-1]}
hubs_until=$(( SECONDS + 60 ))
until grep -qs "waiting for" "$out/logs/grid_sim.log" && grep -qs "DDS:" "$out/logs/utility.log"; do
  kill -0 "$gs_pid" 2>/dev/null && kill -0 "$ut_pid" 2>/dev/null || break  # its exit is reported below
  (( SECONDS < hubs_until )) || { echo "multinode: grid_sim or the utility not set up after 60 s; starting the houses anyway" >&2; break; }
  sleep 0.1
done
# The houses come from one spawner (lib/spawner.sh); a restart later is a process of its own.
spawner_open "$bin/gei_agent" "$out/logs/spawned_exits.txt"
for h in $houses; do
  k=${node_of[$h]}
  house_crash=()
  [[ -n "${kill_step[house_$h]+x}" ]] && house_crash=($(crash_opt "house_$h"))
  start "$k" "house_$h" "$out/nodes/$k" "$bin/gei_agent" run "${common[@]}" --out "$out/nodes/$k" --house "$h" "${house_crash[@]}"
done
spawner_close
echo "multinode: $nodes nodes on $subnet.0/24 (namespaces gei${tag}-*), grid_sim and utility on node 0, $(wc -w <<< "$houses") houses on nodes 1..$((nodes - 1)); results in $out"

# Faults on a node's link.
if [[ -n "$loss_node" ]]; then
  ns=$(ns_of "$loss_node")
  ip netns exec "$ns" nft add table inet gei_loss &&
    ip netns exec "$ns" nft add chain inet gei_loss out '{ type filter hook output priority 0 ; }' &&
    ip netns exec "$ns" nft add rule inet gei_loss out oifname eth0 numgen random mod 100 '<' "$loss_pct" drop ||
    fail "cannot install the packet loss rule on node $loss_node"
  echo "multinode: node $loss_node drops $loss_pct % of what it sends"
fi
if [[ -n "$rate_node" ]]; then
  ip netns exec "$(ns_of "$rate_node")" tc qdisc add dev eth0 root tbf rate "${rate_kbit}kbit" burst 16kb latency 200ms ||
    fail "cannot cap node $rate_node's link"
  echo "multinode: node $rate_node sends at most $rate_kbit kbit/s"
fi
source "$root/launch_scripts/lib/grid_sim_progress.sh"
wait_step() {  # step index: grid_sim has started it
  while kill -0 "$gs_pid" 2>/dev/null; do
    grid_sim_began "$out/logs/grid_sim.log" "$1" && return 0
    sleep 0.2
  done
  return 1
}
if [[ -n "$cut_node" ]]; then
  (
    wait_step "$cut_at" || exit 0
    ip -n "$br_ns" link set "vb$cut_node" down && echo "multinode: node $cut_node's link down at step $cut_at" >> "$out/logs/faults.log"
    (( cut_steps > 0 )) || exit 0
    wait_step $((cut_at + cut_steps)) || exit 0
    ip -n "$br_ns" link set "vb$cut_node" up && echo "multinode: node $cut_node's link up at step $((cut_at + cut_steps))" >> "$out/logs/faults.log"
  ) &
  watch_pids+=($!)
fi

# The run ends when grid_sim ends; the others follow its final clock. Meanwhile a process
# that dies is restarted when asked (--kill ... --restart-after, --restart-failed).
gs_done_rc=""
fault_watching && fault_supervise "$gs_pid"
if [[ -n "$gs_done_rc" ]]; then rc_gs=$gs_done_rc; else wait "$gs_pid"; rc_gs=$?; fi
rc=${failed_rc:-0}
[[ $rc_gs -ne 0 ]] && { echo "multinode: grid_sim failed with exit code $rc_gs" >&2; rc=$rc_gs; }
deadline=$((SECONDS + 30))
for p in "${pids[@]}"; do
  [[ "$p" == "$gs_pid" || "$p" == "$ds_pid" ]] && continue
  while kill -0 "$p" 2>/dev/null && [[ $SECONDS -lt $deadline ]]; do sleep 0.2; done
  if kill -0 "$p" 2>/dev/null; then
    echo "multinode: ${pid_name[$p]} did not stop after the run; killing it" >&2
    kill -KILL "$p" 2>/dev/null; proc_rc "$p"
    [[ $rc -eq 0 && -z "$cut_node$loss_node" ]] && rc=1
    continue
  fi
  proc_rc "$p"; prc=$?
  name="${pid_name[$p]}"
  [[ -n "${kill_step[$name]+x}" && -z "${kill_restart[$name]:-}" ]] && continue  # killed on purpose, not back
  if [[ $prc -ne 0 && $rc -eq 0 && -z "$cut_node$loss_node" ]]; then
    echo "multinode: ${pid_name[$p]} failed with exit code $prc; the end of ${pid_out[$p]}:" >&2
    tail -n 5 "${pid_out[$p]}" >&2
    rc=$prc
  fi
done
[[ -n "$ds_pid" ]] && { kill -TERM "$ds_pid" 2>/dev/null; wait "$ds_pid" 2>/dev/null; }
pids=()
cleanup
trap - INT TERM EXIT
exit $rc
