# Process kills and restarts for the launchers (sourced by run_scenario.sh and multinode.sh):
#   --kill WHO --kill-at-step K [--kill-phase P] [--restart-after S]   (repeatable)
#   --restart-failed [N]
# The caller sources lib/spawner.sh (proc_rc) and defines `fault_die MESSAGE` (exit 2 with its name), `start ARGS...` (starts a
# process; it records `cmd_of[NAME]` as its own quoted ARGS so that a restart repeats
# them), the arrays `pids` and `pid_name`, and `out` (DIR/logs/restarts.log is written).
declare -A kill_step=() kill_phase=() kill_restart=() cmd_of=() restarts_of=()
last_kill=""; restart_max=0; fault_used=0; failed_rc=""

# fault_arg "$@": takes a fault option off the front of the command line; sets fault_used to
# the number of words it took (0: not a fault option).
fault_arg() {
  fault_used=0
  case "$1" in
    --kill) [[ $# -ge 2 ]] || fault_die "--kill needs WHO"; last_kill="$2"; kill_step[$2]=""; fault_used=2 ;;
    --kill-at-step|--kill-phase|--restart-after)
      [[ -n "$last_kill" ]] || fault_die "$1 goes with --kill (after it)"
      [[ $# -ge 2 ]] || fault_die "$1 needs a value"
      case "$1" in
        --kill-at-step) kill_step[$last_kill]="$2" ;;
        --kill-phase) kill_phase[$last_kill]="$2" ;;
        --restart-after) kill_restart[$last_kill]="$2" ;;
      esac
      fault_used=2 ;;
    --restart-failed) if [[ "${2:-}" =~ ^[0-9]+$ ]]; then restart_max="$2"; fault_used=2; else restart_max=3; fault_used=1; fi ;;
  esac
}

# fault_check ALLOW_DISCOVERY (1 or 0): every --kill's WHO, step, phase and delay
# are valid (phases: ranges|plan|operation for a house, the utility, grid_sim and the
# Discovery Server); the defaults filled in.
fault_check() {
  local allow_discovery="$1" who r
  for who in "${!kill_step[@]}"; do
    if [[ "$allow_discovery" == 1 ]]; then
      [[ "$who" =~ ^house_[0-9]+$ || "$who" == utility || "$who" == grid_sim || "$who" == discovery ]] ||
        fault_die "--kill expects house_<id>, utility, grid_sim or discovery, got '$who'"
    else
      [[ "$who" =~ ^house_[0-9]+$ || "$who" == utility || "$who" == grid_sim ]] ||
        fault_die "--kill expects house_<id>, utility or grid_sim, got '$who'"
    fi
    [[ "${kill_step[$who]}" =~ ^[0-9]+$ ]] || fault_die "--kill $who needs --kill-at-step K with K a step number (0-based), got '${kill_step[$who]}'"
    if [[ "$who" == discovery || "$who" == grid_sim ]]; then
      kill_phase[$who]="${kill_phase[$who]:-ranges}"
      [[ "${kill_phase[$who]}" =~ ^(ranges|plan|operation)$ ]] ||
        fault_die "--kill-phase for $who expects ranges, plan or operation, got '${kill_phase[$who]}'"
    elif [[ "$who" == utility ]]; then
      kill_phase[$who]="${kill_phase[$who]:-plan}"
      [[ "${kill_phase[$who]}" =~ ^(ranges|plan|operation)$ ]] ||
        fault_die "--kill-phase for the utility expects ranges, plan or operation, got '${kill_phase[$who]}'"
    else
      kill_phase[$who]="${kill_phase[$who]:-ranges}"
      [[ "${kill_phase[$who]}" =~ ^(ranges|plan|operation)$ ]] ||
        fault_die "--kill-phase for a house expects ranges, plan or operation, got '${kill_phase[$who]}'"
    fi
    r="${kill_restart[$who]:-}"
    [[ -z "$r" || "$r" =~ ^[0-9]+([.][0-9]+)?$ ]] || fault_die "--restart-after expects seconds, got '$r'"
  done
}

# The --crash-at option of a process killed on purpose (it kills itself where asked).
crash_opt() { [[ -n "${kill_step[$1]+x}" ]] && echo "--crash-at ${kill_step[$1]}:${kill_phase[$1]}"; }

# True when the supervision loop has anything to do.
fault_watching() { [[ ${#kill_restart[@]} -gt 0 || $restart_max -gt 0 || -n "${kill_step[discovery]+x}" ]]; }

drop_pid() { local q keep=(); for q in "${pids[@]}"; do [[ "$q" != "$1" ]] && keep+=("$q"); done; pids=("${keep[@]}"); }

# Starts a dead process again with --resume (and without its fault injection).
fault_restart() {  # old pid, why
  local old="$1" name="${pid_name[$1]}" cmd step
  cmd="$(sed -E 's/--crash-at [^ ]+ //' <<< "${cmd_of[$name]}")"
  eval "start $cmd --resume"
  drop_pid "$old"
  restarts_of[$name]=$(( ${restarts_of[$name]:-0} + 1 ))
  step=$(grep -o "\] step [0-9]*/" "$out/logs/grid_sim.log" 2>/dev/null | tail -1 | grep -o "[0-9]*" | head -1)
  echo "$(date -u +%H:%M:%S) $name restarted (${restarts_of[$name]}): $2; grid_sim had completed ${step:-0} steps" >> "$out/logs/restarts.log"
}

# fault_supervise GRID_SIM_PID [HOOK]: until grid_sim ends, restarts what was killed on
# purpose (after its delay) and, with --restart-failed, houses and the utility that died;
# grid_sim killed on purpose comes back with --resume. HOOK runs every round (the Discovery
# Server's kill). Sets gs_pid (grid_sim's process now) and gs_done_rc (its exit code when
# it is already reaped), and failed_rc for a process that died unasked and was not
# restarted.
fault_supervise() {
  gs_pid="$1"; local hook="${2:-}" p name prc
  gs_done_rc=""
  while true; do
    if ! kill -0 "$gs_pid" 2>/dev/null; then
      if [[ -n "${kill_restart[grid_sim]:-}" && ${restarts_of[grid_sim]:-0} -eq 0 ]]; then
        wait "$gs_pid" 2>/dev/null; gs_done_rc=$?
        if (( gs_done_rc != 0 )); then
          sleep "${kill_restart[grid_sim]}"
          fault_restart "$gs_pid" "killed at step ${kill_step[grid_sim]} (${kill_phase[grid_sim]}), restarted after ${kill_restart[grid_sim]} s"
          gs_pid=${pids[-1]}; gs_done_rc=""
          continue
        fi
      fi
      break
    fi
    [[ -n "$hook" ]] && "$hook"
    for p in "${pids[@]}"; do
      [[ -z "$p" || "$p" == "$gs_pid" ]] && continue
      name="${pid_name[$p]}"
      [[ "$name" == house_* || "$name" == utility ]] || continue
      kill -0 "$p" 2>/dev/null && continue
      proc_rc "$p"; prc=$?
      [[ $prc -eq 0 ]] && { drop_pid "$p"; continue; }
      if [[ -n "${kill_restart[$name]:-}" && ${restarts_of[$name]:-0} -eq 0 ]]; then
        sleep "${kill_restart[$name]}"
        fault_restart "$p" "killed at step ${kill_step[$name]} (${kill_phase[$name]}), restarted after ${kill_restart[$name]} s"
      elif (( ${restarts_of[$name]:-0} < restart_max )); then
        fault_restart "$p" "exited with code $prc"
      else
        drop_pid "$p"
        echo "${0##*/}: $name exited with code $prc and is not restarted" >&2
        [[ -n "${kill_step[$name]+x}" && -z "${kill_restart[$name]:-}" ]] || failed_rc=${failed_rc:-$prc}
      fi
    done
    sleep 0.2
  done
}
