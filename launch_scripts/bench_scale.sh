#!/usr/bin/env bash
# Scale benchmark (see bench_scale.py): 85, 170, 340 houses over network-namespace nodes.
#   launch_scripts/bench_scale.sh [--sizes 1,2,4] [--out DIR] [--bin DIR] [--only coordination|mpc]
#                                 [--discovery server|unicast] [--secure]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# The command line is checked before set-up, so that --help or a typo starts no build
# (bench_scale.py checks the values).
args=("$@")
while [[ $# -gt 0 ]]; do
  case "$1" in
    -h|--help) exec /usr/bin/python3 "$root/launch_scripts/bench_scale.py" --help ;;
    --secure) shift ;;
    --sizes|--out|--bin|--only|--discovery) [[ $# -ge 2 ]] || { echo "bench_scale.sh: $1 needs a value" >&2; exit 2; }; shift 2 ;;
    --sizes=*|--out=*|--bin=*|--only=*|--discovery=*) shift ;;
    *) echo "bench_scale.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
"$root/launch_scripts/setup.sh" > /dev/null
exec /usr/bin/python3 "$root/launch_scripts/bench_scale.py" "${args[@]}"
