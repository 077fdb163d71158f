#!/usr/bin/env bash
# Runtime benchmark (see bench_runtime.py): prints coordination overhead per phase with all
# ~85 agents, start-up time, whole-run wall time, summed peak RSS and idle CPU.
#   launch_scripts/bench_runtime.sh [--secure]   (--secure: also the coordination run secured, beside the plain one)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# The command line is checked before set-up, so that --help or a typo starts no build.
for arg in "$@"; do
  case "$arg" in
    -h|--help) exec /usr/bin/python3 "$root/launch_scripts/bench_runtime.py" --help ;;
    --secure) ;;
    *) echo "bench_runtime.sh: unknown option '$arg' (expected --secure or nothing)" >&2; exit 2 ;;
  esac
done
"$root/launch_scripts/setup.sh" > /dev/null
exec /usr/bin/python3 "$root/launch_scripts/bench_runtime.py" "$@"
