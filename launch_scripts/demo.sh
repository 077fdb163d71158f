#!/usr/bin/env bash
# The demo: set-up if needed, then the default scenario (modified IEEE 123, 85 houses,
# 09:00-13:00, TG back at 11:45) with one process per house, then the report
# (report.html with every figure) and a short summary.
#   launch_scripts/demo.sh [--out DIR] [--scenario FILE] [run_scenario.sh options...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/results/demo_$(date +%Y%m%d_%H%M%S)"
scenario="$root/data/scenarios/ieee123_blackstart.yaml"
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
    *) extra+=("$1"); shift ;;
  esac
done
"$root/launch_scripts/setup.sh"
mkdir -p "$out"
echo "demo: running $(basename "$scenario") into $out"
rc=0
# Progress on the terminal (step k of K, elapsed, estimated remaining) while the run goes;
# run_scenario.sh stays in the foreground so that Ctrl-C reaches it.
/usr/bin/python3 "$root/launch_scripts/progress.py" "$out" & prog=$!
"$root/launch_scripts/run_scenario.sh" "$scenario" --out "$out" ${extra[@]+"${extra[@]}"} || rc=$?
kill "$prog" 2>/dev/null || true
wait "$prog" 2>/dev/null || true
if [[ -f "$out/summary.json" ]]; then
  /usr/bin/python3 "$root/launch_scripts/make_report.py" "$out" > "$out/make_report.out" 2>&1 ||
    echo "demo: the report failed; see $out/make_report.out"
  /usr/bin/python3 "$root/launch_scripts/print_summary.py" "$out"
fi
echo "demo: results in $out"
exit $rc
