#!/usr/bin/env bash
# The demo: set-up if needed, then the default scenario (modified IEEE 123, 85 houses,
# 09:00-13:00, TG back at 11:45) with one process per house, then the report
# (report.html with every figure) and a short summary.
#   launch_scripts/demo.sh [--out DIR] [--scenario FILE] [--live] [--pacing S] [--port P]
#                          [--no-setup] [run_scenario.sh options...]
#   --live       the live dashboard beside the run (docs/dashboard.md); its URL is printed,
#                and it keeps serving after the run until Ctrl-C
#   --pacing S   wall seconds per step (the scenario's runtime.pacing_s), e.g. 5 for a
#                visitor to follow each step
#   --port P     the dashboard's port on 127.0.0.1 (default 8050; 0: any free one)
#   --no-setup   skip setup.sh (the build is already there)
#   --secure     DDS Security (run_scenario.sh --secure); the dashboard is then the
#                read-only "observer" identity
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/results/demo_$(date +%Y%m%d_%H%M%S)"
scenario="$root/data/scenarios/ieee123_blackstart.yaml"
live=0; pacing=""; port=8050; setup=1; domain=""; discovery=server; secure=0; security_dir=""
extra=()
die() { echo "demo: $*" >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) [[ $# -ge 2 ]] || die "--out needs a folder"; out="$2"; shift 2 ;;
    --scenario) [[ $# -ge 2 ]] || die "--scenario needs a file"; scenario="$2"; shift 2 ;;
    --live) live=1; shift ;;
    --pacing) [[ $# -ge 2 ]] || die "--pacing needs seconds per step"; pacing="$2"; shift 2 ;;
    --port) [[ $# -ge 2 ]] || die "--port needs a port number"; port="$2"; shift 2 ;;
    --no-setup) setup=0; shift ;;
    # Kept here and passed on: the dashboard must join the run's DDS domain and discovery.
    --domain) [[ $# -ge 2 ]] || die "--domain needs a number"; domain="$2"; extra+=("$1" "$2"); shift 2 ;;
    --discovery) [[ $# -ge 2 ]] || die "--discovery needs server or simple"; discovery="$2"; extra+=("$1" "$2"); shift 2 ;;
    --secure) secure=1; shift ;;
    --security-dir) [[ $# -ge 2 ]] || die "--security-dir needs a folder"; secure=1; security_dir="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) extra+=("$1"); shift ;;
  esac
done
[[ -f "$scenario" ]] || die "scenario file '$scenario' not found"
if [[ -n "$pacing" ]]; then
  [[ "$pacing" =~ ^[0-9]+([.][0-9]+)?$ ]] || die "--pacing '$pacing': expected seconds per step, a number >= 0 (e.g. 5)"
fi
[[ "$port" =~ ^[0-9]+$ && "$port" -le 65535 ]] || die "--port '$port': expected a port number in 0-65535"
[[ $setup -eq 1 ]] && "$root/launch_scripts/setup.sh"
mkdir -p "$out/logs"
out="$(cd "$out" && pwd)"

if [[ -n "$pacing" ]]; then
  # A copy of the scenario with runtime.pacing_s set; its relative paths made absolute.
  /usr/bin/python3 - "$scenario" "$out/scenario.yaml" "$pacing" <<'EOF'
import pathlib, re, sys
src, dst, pacing = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]), sys.argv[3]
text = src.read_text()
def absolute(m):
    p = pathlib.Path(m.group(3).strip("\"'"))
    return m.group(1) + m.group(2) + str(p if p.is_absolute() else (src.parent / p).resolve())
text = re.sub(r"^(\s*)(feeder:\s*|profiles_dir:\s*)([^\s#]+)", absolute, text, flags=re.M)
if re.search(r"^\s+pacing_s:", text, flags=re.M):
    text = re.sub(r"^(\s+pacing_s:\s*)[^\s#]+", lambda m: m.group(1) + pacing, text, flags=re.M)
elif re.search(r"^runtime:", text, flags=re.M):
    text = re.sub(r"^runtime:.*$", lambda m: m.group(0) + f"\n  pacing_s: {pacing}", text, count=1, flags=re.M)
else:
    text += f"\nruntime:\n  pacing_s: {pacing}\n"
dst.write_text(text)
EOF
  scenario="$out/scenario.yaml"
fi

if [[ $secure -eq 1 ]]; then
  # The security files made before the run, so that the dashboard (the read-only
  # "observer" identity) can use them from its start; run_scenario.sh reuses them.
  security_dir="${security_dir:-$out/security}"
  "$root/launch_scripts/make_security.sh" "$scenario" "$security_dir" > "$out/logs/make_security.out" 2>&1 ||
    { cat "$out/logs/make_security.out" >&2; die "make_security.sh failed"; }
  security_dir="$(cd "$security_dir" && pwd)"
  extra+=(--security-dir "$security_dir")
fi

dash_pid=""
stop_dashboard() {
  [[ -n "$dash_pid" ]] && kill -TERM "$dash_pid" 2>/dev/null && wait "$dash_pid" 2>/dev/null
  dash_pid=""
}
if [[ $live -eq 1 ]]; then
  [[ -x "$root/build/bin/dashboard" ]] || die "$root/build/bin/dashboard missing; run launch_scripts/setup.sh"
  # The run's DDS domain, chosen here so that the dashboard can join it.
  if [[ -z "$domain" ]]; then
    domain=$(( ($$ % 80) + 20 ))
    extra+=(--domain "$domain")
  fi
  dash_env=()
  if [[ $secure -eq 1 ]]; then
    # Secured runs discover by unicast (launch_scripts/lib/unicast_layout.sh): the dashboard
    # announces itself to the two hubs' ports under RTPS participant id 119, which the
    # layout leaves free.
    dash_env=(GEI_SECURITY_DIR="$security_dir" GEI_DDS_PARTICIPANT_ID=119
              GEI_DDS_PEERS="127.0.0.1:$((7400 + 250 * domain + 10)),127.0.0.1:$((7400 + 250 * domain + 12))")
  elif [[ "$discovery" == server ]]; then
    dash_env=(GEI_DISCOVERY_SERVER="127.0.0.1:$((11811 + domain))")
  fi
  env ${dash_env[@]+"${dash_env[@]}"} "$root/build/bin/dashboard" --scenario "$scenario" --domain "$domain" --port "$port" \
    > "$out/logs/dashboard.out" 2>&1 &
  dash_pid=$!
  trap 'stop_dashboard; exit 130' INT TERM
  url=""
  for _ in $(seq 1 100); do
    url=$(grep -o 'http://127\.0\.0\.1:[0-9]*/' "$out/logs/dashboard.out" 2>/dev/null | head -1 || true)
    [[ -n "$url" ]] && break
    kill -0 "$dash_pid" 2>/dev/null || break
    sleep 0.1
  done
  if [[ -z "$url" ]]; then
    cat "$out/logs/dashboard.out" >&2
    stop_dashboard
    die "the dashboard did not start (its log: $out/logs/dashboard.out)"
  fi
  echo "demo: live dashboard at $url"
fi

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
if [[ -n "$dash_pid" ]] && kill -0 "$dash_pid" 2>/dev/null; then
  echo "demo: the dashboard keeps serving the run at $url; Ctrl-C to stop it"
  echo "demo: later, replay it with: build/bin/dashboard --replay $out --scenario $scenario"
  wait "$dash_pid" || true
fi
exit $rc
