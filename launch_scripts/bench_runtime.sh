#!/usr/bin/env bash
# Runtime benchmark (see bench_runtime.py): prints coordination overhead per phase with all
# ~85 agents, start-up time, whole-run wall time, summed peak RSS and idle CPU.
#   launch_scripts/bench_runtime.sh [--secure]   (--secure: also the coordination run secured, beside the plain one)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/launch_scripts/setup.sh" > /dev/null
exec /usr/bin/python3 "$root/launch_scripts/bench_runtime.py" "$@"
