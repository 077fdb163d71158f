#!/usr/bin/env bash
# Runs one scenario: grid_sim, the utility and one gei_agent process per house, over DDS.
#   launch_scripts/run_scenario.sh SCENARIO --out DIR [options]
# Options:
#   --controller greedy|mpc   override the scenario's controller
#   --domain N                DDS domain id (default: derived from this script's PID)
#   --discovery server|simple|unicast   Fast DDS Discovery Server (default), simple
#                             multicast discovery, or the unicast discovery of --secure
#                             without security (launch_scripts/lib/unicast_layout.sh)
#   --ds-port P               discovery server port (default 11811 + domain)
#   --bin DIR                 where the executables are (default build/bin)
#   --skip-house ID           fault injection: never start this house's agent
#   --kill-house ID --kill-after S   fault injection: kill that agent S seconds after start
#   --kill WHO --kill-at-step K [--kill-phase P] [--restart-after S]   (repeatable)
#                             kill -9 at step K (0-based) of WHO: house_ID before its range
#                             (P = ranges, the default), once it is sent (P = plan) or before
#                             its operation (P = operation), the utility before its plan (P =
#                             plan, the default) or on the clock of P = ranges or operation,
#                             grid_sim once the clock of phase P is out, or the Discovery
#                             Server (`discovery`) once that clock is out (a watcher looks
#                             every 20 ms: a shorter phase may be over); restarted
#                             S seconds later (with --resume) when --restart-after is given
#                             (the Discovery Server no sooner than 7 s: its lease run out)
#   --restart-failed [N]      a house or utility process that dies is restarted with
#                             --resume, at most N times (default 3); DIR/logs/restarts.log
#                             says who and when
#   --absent-house ID --absent-steps K-M   the reference for an absence: that house is
#                             silent for steps K..M and back after, without a crash
#   --utility-opt OPT         pass OPT on to utility_controller run (repeatable), e.g.
#                             --utility-opt --snapshots (MILP inputs to DIR/snapshots)
#   --secure                  DDS Security: certificates and permissions per participant
#                             (make_security.sh, into DIR/security unless --security-dir),
#                             encrypted data, unicast discovery towards grid_sim and the
#                             utility (no Discovery Server: Fast DDS 2.9's aborts secured)
#   --security-dir D          reuse (or write) the security files in D
# Every process's log lands in DIR/logs. On Ctrl-C or a failure every child is stopped by
# its PID. Exit code: 0 when every process ended well, else the first failure's code.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { awk 'NR > 1 && /^#/ { print; next } NR > 1 { exit }' "$0"; }  # the header comment
[[ $# -ge 1 ]] || { usage; exit 2; }
[[ "$1" == -h || "$1" == --help ]] && { usage; exit 0; }
[[ "$1" != -* ]] || { echo "run_scenario.sh: unknown option '$1' (the SCENARIO file comes first)" >&2; usage >&2; exit 2; }
scenario="$1"; shift
out=""; controller=""; domain=$(( ($$ % 80) + 20 )); discovery=server; ds_port=""
bin="$root/build/bin"; skip_house=""; kill_house=""; kill_after=""; utility_opts=(); secure=0; security_dir=""
absent_house=""; absent_steps=""
fault_die() { echo "run_scenario.sh: $1" >&2; exit 2; }
# Kills by process name (--kill is repeatable; the options after it set its step, phase, restart).
source "$root/launch_scripts/lib/process_faults.sh"
source "$root/launch_scripts/lib/spawner.sh"
while [[ $# -gt 0 ]]; do
  fault_arg "$@"
  (( fault_used > 0 )) && { shift "$fault_used"; continue; }
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --controller) controller="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --discovery) discovery="$2"; shift 2 ;;
    --ds-port) ds_port="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --skip-house) skip_house="$2"; shift 2 ;;
    --kill-house) kill_house="$2"; shift 2 ;;
    --kill-after) kill_after="$2"; shift 2 ;;
    --utility-opt) utility_opts+=("$2"); shift 2 ;;
    --absent-house) absent_house="$2"; shift 2 ;;
    --absent-steps) absent_steps="$2"; shift 2 ;;
    --secure) secure=1; shift ;;
    --security-dir) security_dir="$2"; secure=1; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "run_scenario.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ -n "$out" ]] || { echo "run_scenario.sh: --out DIR is required" >&2; exit 2; }
[[ -f "$scenario" ]] || { echo "run_scenario.sh: scenario file '$scenario' not found" >&2; exit 2; }
[[ "$discovery" =~ ^(server|simple|unicast)$ ]] || { echo "run_scenario.sh: --discovery expects server, simple or unicast, got '$discovery'" >&2; exit 2; }
bad() { echo "run_scenario.sh: $1" >&2; exit 2; }
fault_check 1
[[ -z "${kill_step[discovery]+x}" || ( $secure -eq 0 && "$discovery" == server ) ]] ||
  bad "--kill discovery needs the Discovery Server (not --secure or --discovery simple|unicast)"
[[ -z "$absent_house$absent_steps" || ( -n "$absent_house" && "$absent_steps" =~ ^[0-9]+-[0-9]+$ ) ]] ||
  bad "--absent-house ID goes with --absent-steps K-M (0-based steps), got '$absent_house' and '$absent_steps'"
for exe in grid_sim utility_controller gei_agent; do
  [[ -x "$bin/$exe" ]] || { echo "run_scenario.sh: $bin/$exe missing; run launch_scripts/setup.sh" >&2; exit 2; }
done
mkdir -p "$out/logs"
out="$(cd "$out" && pwd)"
ds_port="${ds_port:-$((11811 + domain))}"

houses=$("$bin/grid_sim" houses --scenario "$scenario") || exit 2

declare -A pid_name=()
pids=()
ds_pid=""
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  sleep 1
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  spawner_close  # the spawner ends once its children are gone
  [[ -n "$ds_pid" ]] && kill -TERM "$ds_pid" 2>/dev/null
  [[ "${ds_watch_pid:-}" =~ ^[0-9]+$ ]] && kill -TERM "$ds_watch_pid" 2>/dev/null
  wait 2>/dev/null
}
on_signal() { echo "run_scenario.sh: interrupted; stopping all processes" >&2; cleanup; exit 130; }
trap on_signal INT TERM

if [[ $secure -eq 1 ]]; then
  security_dir="${security_dir:-$out/security}"
  "$root/launch_scripts/make_security.sh" "$scenario" "$security_dir" --bin "$bin" > "$out/logs/make_security.out" 2>&1 ||
    { cat "$out/logs/make_security.out" >&2; exit 2; }
  export GEI_SECURITY_DIR="$(cd "$security_dir" && pwd)"
  discovery=unicast  # secured, always (Fast DDS 2.9's Discovery Server aborts secured)
fi
if [[ "$discovery" == unicast ]]; then
  # Fixed ports (launch_scripts/lib/unicast_layout.sh), each house announced to its group's
  # two hub participants and they to it.
  source "$root/launch_scripts/lib/unicast_layout.sh"
  entries=(); for h in $houses; do entries+=("$h=127.0.0.1"); done
  unicast_layout "$domain" 127.0.0.1 "${entries[@]}" || exit 2
elif [[ "$discovery" == server ]]; then
  # The server binary itself (not the fastdds python wrapper), so that its PID is the
  # process to stop.
  # A restarted server comes back under server id 1 (a new GUID prefix), which the clients
  # know of from the start: common/dds/Participant.cpp says why.
  start_discovery() {  # SERVER_ID
    fast-discovery-server -i "$1" -l 127.0.0.1 -p "$ds_port" -x "$root/data/dds/discovery_server.xml" >> "$out/logs/discovery_server.out" 2>&1 &
    ds_pid=$!
  }
  start_discovery 0
  export GEI_DISCOVERY_SERVER="127.0.0.1:$ds_port"
  if [[ -n "${kill_restart[discovery]:-}" ]]; then export GEI_DISCOVERY_SERVER_IDS=0,1; fi
  sleep 0.5
  # A server that cannot listen exits at once: the port is taken, most likely by another
  # run on the same domain, whose participants this run's would then meet.
  kill -0 "$ds_pid" 2>/dev/null || {
    echo "run_scenario.sh: the Discovery Server could not listen on 127.0.0.1:$ds_port (domain $domain):" \
         "is another run using domain $domain? Pick another with --domain N (or the port with --ds-port P)." >&2
    tail -n 3 "$out/logs/discovery_server.out" >&2
    exit 2
  }
fi

start() {  # name, command...  (a restart of the same name keeps its participant id)
  local name="$1" pid env=(); shift
  cmd_of[$name]="$(printf '%q ' "$name" "$@")"
  if [[ "$discovery" == unicast ]]; then
    env=(GEI_DDS_PARTICIPANT_ID="${layout_id[$name]}" GEI_DDS_PEERS="${layout_peers[$name]}"
         GEI_DDS_GROUPS="${layout_groups[$name]:-}")
    export "${env[@]}"
  fi
  if [[ -n "$spawner_to" && "$1" == "$bin/gei_agent" ]]; then
    shift
    spawner_start - "$out/logs/$name.out" "${env[@]}" -- "$@" ||
      { echo "run_scenario.sh: cannot start $name through the spawner" >&2; cleanup; exit 1; }
    pid=$spawned_pid
  else
    "$@" >> "$out/logs/$name.out" 2>&1 &
    pid=$!
  fi
  pids+=($pid)
  pid_name[$pid]="$name"
}
common=(--scenario "$scenario" --domain "$domain" --out "$out")
start grid_sim "$bin/grid_sim" run "${common[@]}" $(crash_opt grid_sim)
gs_pid=${pids[0]}
fault=($(crash_opt utility))
start utility "$bin/utility_controller" run "${common[@]}" ${controller:+--controller "$controller"} "${utility_opts[@]}" "${fault[@]}"
# The houses come from one spawner (lib/spawner.sh); a restart later is a process of its own.
spawner_open "$bin/gei_agent" "$out/logs/spawned_exits.txt"
n=0
for h in $houses; do
  [[ "$h" == "$skip_house" ]] && { echo "fault injection: house $h not started" > "$out/logs/house_$h.out"; continue; }
  fault=($(crash_opt "house_$h"))
  [[ "$h" == "$absent_house" ]] && fault+=(--absent-steps "$absent_steps")
  start "house_$h" "$bin/gei_agent" run "${common[@]}" --house "$h" "${fault[@]}"
  n=$((n + 1))
done
spawner_close
echo "run_scenario: grid_sim, utility and $n houses started (domain $domain, discovery $discovery); results in $out"

killed_pid=""
if [[ -n "$kill_house" ]]; then
  for p in "${pids[@]}"; do [[ "${pid_name[$p]}" == "house_$kill_house" ]] && killed_pid=$p; done
  ( sleep "${kill_after:-5}"; kill -KILL "$killed_pid" 2>/dev/null ) &
fi

# The run ends when grid_sim ends; the others follow its final clock. Meanwhile a house
# that dies is restarted when asked (--kill ... --restart-after, --restart-failed).
# The Discovery Server is killed once grid_sim's log says step K's clock of phase P is out:
# by a watcher looking every 20 ms (the supervision loop's 0.2 s would miss a short phase),
# which records whether the next clock was out already (the kill then missed its phase).
ds_killed_at=""; ds_restart_min_s=7; ds_watch_pid=""
source "$root/launch_scripts/lib/grid_sim_progress.sh"
watch_discovery_kill() {  # K PHASE
  local log="$out/logs/grid_sim.log" k="$1" phase="$2" next_k="$1" next where
  case "$phase" in ranges) next=plan ;; plan) next=operation ;; *) next=ranges; next_k=$((k + 1)) ;; esac
  until grid_sim_clock_out "$log" "$k" "$phase"; do sleep 0.02; done
  kill -KILL "$ds_pid" 2>/dev/null
  where="in its $phase phase"
  grid_sim_clock_out "$log" "$next_k" "$next" && where="after its $phase phase (step $next_k's $next clock was out already)"
  echo "$(date -u +%H:%M:%S) discovery server killed at step $k $where" >> "$out/logs/restarts.log"
}
discovery_fault() {
  if [[ -n "${kill_step[discovery]+x}" && -z "$ds_watch_pid" ]]; then
    watch_discovery_kill "${kill_step[discovery]}" "${kill_phase[discovery]}" &
    ds_watch_pid=$!
  fi
  if [[ "$ds_watch_pid" =~ ^[0-9]+$ ]] && ! kill -0 "$ds_watch_pid" 2>/dev/null; then
    wait "$ds_watch_pid" 2>/dev/null; wait "$ds_pid" 2>/dev/null
    ds_watch_pid=done; ds_killed_at=$SECONDS
  fi
  # Back no sooner than its clients have dropped the dead one (its 5 s lease, and 2 s), and
  # under the other server id (data/dds/discovery_server.xml, common/dds/Participant.cpp).
  local asked=${kill_restart[discovery]:-0} after
  after=${asked%.*}
  (( after < ds_restart_min_s )) && after=$ds_restart_min_s
  if [[ -n "$ds_killed_at" && "$ds_killed_at" != done && -n "${kill_restart[discovery]:-}" ]] &&
     (( SECONDS - ds_killed_at >= after )); then
    start_discovery 1
    ds_killed_at=done
    echo "$(date -u +%H:%M:%S) discovery server restarted (1) after $after s (asked $asked s; at least $ds_restart_min_s, its lease run out)" >> "$out/logs/restarts.log"
  fi
}
gs_done_rc=""
fault_watching && fault_supervise "$gs_pid" discovery_fault
if [[ -n "$gs_done_rc" ]]; then rc_gs=$gs_done_rc; else wait "$gs_pid"; rc_gs=$?; fi
rc=${failed_rc:-0}
[[ $rc_gs -ne 0 ]] && { echo "run_scenario: grid_sim failed with exit code $rc_gs" >&2; rc=$rc_gs; }
deadline=$((SECONDS + 30))
for p in "${pids[@]}"; do
  [[ -z "$p" || "$p" == "$gs_pid" ]] && continue
  while kill -0 "$p" 2>/dev/null && [[ $SECONDS -lt $deadline ]]; do sleep 0.2; done
  if kill -0 "$p" 2>/dev/null; then
    echo "run_scenario: ${pid_name[$p]} did not stop after the run; killing it" >&2
    kill -KILL "$p" 2>/dev/null; proc_rc "$p"
    [[ $rc -eq 0 ]] && rc=1
    continue
  fi
  proc_rc "$p"; prc=$?
  name="${pid_name[$p]}"
  if [[ $prc -ne 0 && "$p" != "$killed_pid" && ( -z "${kill_step[$name]+x}" || -n "${kill_restart[$name]:-}" ) ]]; then
    echo "run_scenario: ${pid_name[$p]} failed with exit code $prc (log: $out/logs/${pid_name[$p]}.log)" >&2
    [[ $rc -eq 0 ]] && rc=$prc
  fi
done
[[ -n "$ds_pid" ]] && { kill -TERM "$ds_pid" 2>/dev/null; wait "$ds_pid" 2>/dev/null; }
[[ "$ds_watch_pid" =~ ^[0-9]+$ ]] && { kill -TERM "$ds_watch_pid" 2>/dev/null; wait "$ds_watch_pid" 2>/dev/null; }
[[ -n "$spawner_pid" ]] && wait "$spawner_pid" 2>/dev/null  # its houses have ended: so does it
trap - INT TERM
exit $rc
