#!/usr/bin/env bash
# The whole test suite: set-up if needed, then every test through ctest.
#   launch_scripts/test.sh [extra ctest arguments, e.g. -R feeder]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/launch_scripts/setup.sh"
cd "$root/build"
ctest --output-on-failure --timeout 900 "$@"
