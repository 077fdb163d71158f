#!/usr/bin/env bash
# The GEI penetration sweep: the default scenario at each penetration, for each controller
# and seed, one results folder per run, then DIR/sweep.csv and the sweep figures.
#   launch_scripts/sweep.sh --penetrations 15,25,50,75,100 --seeds 1 --out DIR [options]
# Options:
#   --penetrations LIST   GEI penetrations in % (default 15,25,50,75,100)
#   --seeds LIST          scenario seeds (default: 1); the seed draws which houses have GEI
#   --controllers LIST    mpc,greedy (default); a controller that is not available makes
#                         its runs fail: they are recorded as failed in sweep.csv
#   --scenario FILE       base scenario (default data/scenarios/ieee123_blackstart.yaml)
#   --domain-base N       DDS domain of the first run (default 180, above the tests' 130-179);
#                         run i uses N + i mod 50
#   --quiet-steps         no per-step progress lines inside each run
# Scenario variants go to DIR/scenarios/, runs to DIR/runs/<controller>_p<pen>_s<seed>/
# (each with its report.html), figures to DIR/figures/. Exit code 0 when every run
# succeeded, 1 when some failed (sweep.csv still written), 2 for bad arguments.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
py=/usr/bin/python3
usage() { sed -n '2,16p' "$0"; }
pens="15,25,50,75,100"; seeds="1"; controllers="mpc,greedy"; out=""
scenario="$root/data/scenarios/ieee123_blackstart.yaml"; domain_base=180; step_progress=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --penetrations) pens="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --controllers) controllers="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --domain-base) domain_base="$2"; shift 2 ;;
    --quiet-steps) step_progress=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "sweep.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ -n "$out" ]] || { echo "sweep.sh: --out DIR is required" >&2; exit 2; }
[[ -f "$scenario" ]] || { echo "sweep.sh: scenario '$scenario' not found" >&2; exit 2; }
IFS=, read -r -a pen_list <<< "$pens"
IFS=, read -r -a seed_list <<< "$seeds"
IFS=, read -r -a ctl_list <<< "$controllers"
for p in "${pen_list[@]}"; do
  [[ "$p" =~ ^[0-9]+(\.[0-9]+)?$ ]] && (( ${p%.*} <= 100 )) || { echo "sweep.sh: penetration '$p' is not a number in 0..100" >&2; exit 2; }
done
for s in "${seed_list[@]}"; do [[ "$s" =~ ^[0-9]+$ ]] || { echo "sweep.sh: seed '$s' is not a non-negative integer" >&2; exit 2; }; done
for c in "${ctl_list[@]}"; do [[ "$c" == mpc || "$c" == greedy ]] || { echo "sweep.sh: controller '$c' is not mpc or greedy" >&2; exit 2; }; done

mkdir -p "$out/scenarios" "$out/runs"
out="$(cd "$out" && pwd)"
csv="$out/sweep.csv"
rm -f "$csv"
n=$(( ${#pen_list[@]} * ${#seed_list[@]} * ${#ctl_list[@]} ))
i=0; failed=0; t_start=$SECONDS
child=""; progress=""
trap 'echo "sweep.sh: interrupted" >&2; [[ -n "$child" ]] && kill -TERM "$child" 2>/dev/null; [[ -n "$progress" ]] && kill -TERM "$progress" 2>/dev/null; wait; exit 130' INT TERM
fmt() { printf "%d:%02d" $(( $1 / 60 )) $(( $1 % 60 )); }
echo "sweep: $n runs ($(basename "$scenario"); penetrations $pens; seeds $seeds; controllers $controllers) into $out"
for c in "${ctl_list[@]}"; do
  for p in "${pen_list[@]}"; do
    for s in "${seed_list[@]}"; do
      i=$((i + 1))
      tag="${c}_p${p}_s${s}"
      variant="$out/scenarios/$tag.yaml"
      run_dir="$out/runs/$tag"
      rm -rf "$run_dir"; mkdir -p "$run_dir"
      elapsed=$((SECONDS - t_start))
      if (( i > 1 )); then remaining=$(( elapsed * (n - i + 1) / (i - 1) )); eta="estimated remaining $(fmt $remaining)"; else eta="estimated remaining: after the first run"; fi
      echo "sweep: run $i of $n ($c, $p % GEI, seed $s), elapsed $(fmt $elapsed), $eta"
      if ! $py "$root/launch_scripts/sweep_collect.py" variant "$scenario" "$variant" "$p" "$c" "$s"; then
        echo "sweep: could not write the scenario variant; stopping" >&2; exit 2
      fi
      domain=$(( domain_base + (i - 1) % 50 ))
      "$root/launch_scripts/run_scenario.sh" "$variant" --out "$run_dir" --controller "$c" --domain "$domain" \
        > "$run_dir/run_scenario.out" 2>&1 &
      child=$!
      # Progress in the background too: a foreground pipeline would hold off the TERM/INT
      # trap until the run ended; `wait` lets the trap stop the run at once.
      progress=""
      if (( step_progress )); then
        $py "$root/launch_scripts/progress.py" "$run_dir" --pid "$child" --interval 2 > >(sed -u 's/^/    /') &
        progress=$!
      fi
      wait "$child"; rc=$?
      [[ -n "$progress" ]] && wait "$progress"
      child=""; progress=""
      cp "$variant" "$run_dir/scenario.yaml"
      $py "$root/launch_scripts/sweep_collect.py" row "$csv" "$run_dir" "$p" "$c" "$s" "$rc" | sed 's/^/    /'
      if [[ $rc -ne 0 ]]; then
        failed=$((failed + 1))
        echo "    run failed (exit code $rc; see $run_dir/run_scenario.out and $run_dir/logs/)"
      else
        $py "$root/launch_scripts/make_report.py" "$run_dir" > "$run_dir/make_report.out" 2>&1 \
          || echo "    report failed: see $run_dir/make_report.out"
      fi
    done
  done
done
echo "sweep: $n runs in $(fmt $((SECONDS - t_start))), $failed failed; $csv"
$py "$root/launch_scripts/sweep_collect.py" figures "$out"
[[ $failed -eq 0 ]] && exit 0 || exit 1
