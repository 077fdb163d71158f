# Houses started by fork from one `gei_agent spawn` process (common/runtime/Spawner.h),
# not by a shell fork and an exec each: a started process then shares the libraries the
# spawner has loaded (sourced by the launchers).
#   spawner_open GEI_AGENT EXITS_FILE   starts the spawner (spawner_pid)
#   spawner_start NETNS OUTPUT NAME=VALUE... -- ARG...   one house; its PID in spawned_pid
#   spawner_close                       no more requests: it ends once its children have
#   proc_rc PID                         the exit code of a process of the run that ended
declare -A spawned=()
spawner_pid=""
spawner_exits=""
spawner_to=""    # the requests' pipe (this shell writes)
spawner_from=""  # the answers' pipe
spawner_open() {
  spawner_exits="$2"
  : > "$spawner_exits"
  coproc SPAWNER { exec "$1" spawn --exits "$spawner_exits"; }
  spawner_pid=$SPAWNER_PID
  # Copies of the coprocess's pipes: bash closes its own when the coprocess ends.
  exec {spawner_to}>&"${SPAWNER[1]}" {spawner_from}<&"${SPAWNER[0]}"
}
spawner_start() {
  [[ -n "$spawner_to" ]] || { echo "spawner: not open" >&2; return 1; }
  local IFS=$'\t'
  printf '%s\n' "$*" >&"$spawner_to" || return 1
  read -r spawned_pid <&"$spawner_from" || return 1
  [[ "$spawned_pid" =~ ^[0-9]+$ ]] || { echo "spawner: ${spawned_pid:-no answer}" >&2; return 1; }
  spawned[$spawned_pid]=1
}
spawner_close() {
  [[ -n "$spawner_to" ]] || return 0
  exec {spawner_to}>&- {spawner_from}<&-
  [[ -n "${SPAWNER[1]:-}" ]] && eval "exec ${SPAWNER[1]}>&- ${SPAWNER[0]}<&-"
  spawner_to=""; spawner_from=""
}
# A process of this shell is waited for; one the spawner forked is read from its record
# (it reaps within 0.1 s; 5 s without a record: the spawner is gone, and 1 is said).
proc_rc() {
  [[ -n "${spawned[$1]:-}" ]] || { wait "$1" 2>/dev/null; return; }
  local line n
  for (( n = 0; n < 50; n++ )); do
    line=$(grep "^$1 " "$spawner_exits" 2>/dev/null | tail -n 1)
    [[ -n "$line" ]] && return "${line#* }"
    sleep 0.1
  done
  return 1
}
