# How far grid_sim's run has come, read from its log (sourced by run_scenario.sh and
# multinode.sh, which act on a process or a link at a chosen step).
#   grid_sim_began LOG K: true once grid_sim has begun step K (0-based). Its log says "all
#   participants ready" before step 0, and "step K/N" once step K-1 is recorded.
grid_sim_began() {
  local log="$1" k="$2"
  if (( k == 0 )); then grep -q "all participants ready" "$log" 2>/dev/null
  else grep -q "\] step $k/" "$log" 2>/dev/null; fi
}
#   grid_sim_clock_out LOG K PHASE: true once grid_sim has sent step K's clock of PHASE
#   (ranges, plan, operation): its log says "step K PHASE: clock out".
grid_sim_clock_out() {
  grep -q "\] step $2 $3: clock out" "$1" 2>/dev/null
}
