#!/usr/bin/env bash
# The whole test suite: set-up if needed, then every test through ctest.
#   launch_scripts/test.sh [extra ctest arguments, e.g. -R feeder]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { sed -n '2,3p' "$0"; }

# ctest runs the whole suite when given an option it does not know, so an option is
# checked against the ones `ctest --help` lists (once ctest is there: set-up installs it).
reject_unknown_options() {
  [[ $# -gt 0 ]] && command -v ctest > /dev/null || return 0
  local known arg name
  known=$(ctest --help | grep -E '^  -' | grep -oE '(^|[ ,])-{1,2}[A-Za-z][-A-Za-z0-9]*' | tr -d ' ,')
  for arg in "$@"; do
    [[ "$arg" == -* ]] || continue
    name="${arg%%=*}"
    grep -qxF -e "$name" <<< "$known" && continue
    [[ "$name" =~ ^-j[0-9]+$ ]] && continue  # ctest's -j with its value attached
    echo "test.sh: unknown option '$arg' (not a ctest option; see ctest --help)" >&2
    exit 2
  done
}

case "${1:-}" in -h|--help) usage; exit 0 ;; esac
reject_unknown_options "$@"
"$root/launch_scripts/setup.sh"
cd "$root/build"
ctest --output-on-failure --timeout 900 "$@"
