#!/usr/bin/env bash
# Scale benchmark (see bench_scale.py): 85, 170, 340 houses over network-namespace nodes.
#   launch_scripts/bench_scale.sh [--sizes 1,2,4] [--out DIR] [--bin DIR] [--only coordination|mpc]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
case "${1:-}" in -h|--help) exec /usr/bin/python3 "$root/launch_scripts/bench_scale.py" --help ;; esac
"$root/launch_scripts/setup.sh" > /dev/null
exec /usr/bin/python3 "$root/launch_scripts/bench_scale.py" "$@"
