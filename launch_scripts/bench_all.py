#!/usr/bin/python3
"""The README's performance table, by command: runs the quick benchmarks (AC power flow,
VSG dynamics, the house model, the coordination runtime) and reads the long figures (the
default MPC run, the 4-node run, the sweep) from the runs that recorded them, saying when
each was made and the machine's load at the time; prints the table in Markdown.

    bench_all.py [--run DIR] [--multinode-run DIR] [--skip-runtime]

--run: a recorded default run (summary.json; default: build/e2e_default_run, the one the
test suite records); --multinode-run: a recorded multinode.sh default run (default:
build/multinode_default_run, the test suite's, secured over 4 nodes). A figure with
no recorded run says so. The machine is shared: compare the load column before figures.
"""
import argparse
import ast
import csv
import datetime
import json
import os
import pathlib
import re
import subprocess
import sys

from cli import parse_args

ROOT = pathlib.Path(__file__).resolve().parents[1]
BIN = ROOT / "build/bin"


def load():
    return os.getloadavg()[0]


def now():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def run(cmd, timeout=1800):
    """Runs a benchmark; returns its stdout and the 1-minute load average before it."""
    before = load()
    p = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed with exit code {p.returncode}:\n{p.stdout[-2000:]}")
    return p.stdout, before


def grab(pattern, text, what):
    m = re.search(pattern, text)
    if not m:
        raise RuntimeError(f"cannot find {what} in the output:\n{text[-1500:]}")
    return m.groups()


def quick_rows(skip_runtime):
    rows = []
    out, ld = run([str(BIN / "bench_powerflow")])
    (reuse,) = grab(r"factorization reused:\s+median ([\d.]+) ms", out, "the power flow's median")
    (switch,) = grab(r"after a switch change:\s+median ([\d.]+) ms", out, "the switch-change median")
    rows.append(("AC power flow, IEEE 123: one solve reusing the factorization / after a switch change",
                 f"{reuse} / {switch} ms", ld, now(), "build/bin/bench_powerflow"))
    out, ld = run([str(BIN / "bench_dynamics")])
    per = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 5 and f[0] in ("1", "2") and f[1] == "0.010":
            per[f[0]] = f[2]
    rows.append(("VSG simulation of one 900 s interval (10 ms step): 1 GFM / 2 GFMs",
                 f"{per.get('1', '?')} / {per.get('2', '?')} ms", ld, now(), "build/bin/bench_dynamics"))
    out, ld = run([str(BIN / "bench_house")])
    cpu = grab(r"CPU ms:\s+median ([\d.]+)\s+p95 ([\d.]+)", out, "the house's CPU per step")
    rows.append(("house: range + operation, CPU per house per step, median / p95", f"{cpu[0]} / {cpu[1]} ms", ld, now(),
                 "build/bin/bench_house"))
    if not skip_runtime:
        out, ld = run([str(ROOT / "launch_scripts/bench_runtime.sh")])
        (start,) = grab(r"all participants matched and ready: ([\d.]+) s", out, "the start-up")
        phases = dict(re.findall(r"phase '(\w+)': ([\d.]+) ms per step", out))
        (rss,) = grab(r"summed peak RSS of all processes: ([\d.]+) GiB", out, "the summed RSS")
        idle = re.search(r"while idle: (\d+) %", out)
        cmd = "launch_scripts/bench_runtime.sh"
        rows.append(("start-up, all 87 participants matched (85 passive houses)", f"{start} s", ld, now(), cmd))
        rows.append(("coordination per phase: ranges / plan / operation",
                     " / ".join(phases.get(k, "?") for k in ("ranges", "plan", "operation")) + " ms", ld, now(), cmd))
        rows.append(("summed peak RSS of all 87 processes", f"{rss} GiB", ld, now(), cmd))
        if idle:
            rows.append(("summed CPU of all processes idle between steps", f"{idle.group(1)} % of one core", ld, now(), cmd))
    return rows


def recorded_rows(run_dir, multinode_dir):
    rows = []

    def when(path):
        t = datetime.datetime.fromtimestamp(path.stat().st_mtime, datetime.timezone.utc)
        return t.strftime("%Y-%m-%d %H:%M UTC") + " (recorded)"

    s_path = run_dir / "summary.json" if run_dir else None
    cmd = "launch_scripts/run_scenario.sh data/scenarios/ieee123_blackstart.yaml --out DIR"
    if s_path and s_path.exists():
        s = json.loads(s_path.read_text())
        mpc = s.get("mpc", {})
        faults = f"; {len(s.get('restarts', []))} restarts in it" if s.get("restarts") else ""
        rows.append((f"default run, 85 houses, MPC: restored load, violations{faults}",
                     f"{s['restored_load_kwh']:.1f} kWh, {s['limit_violations']['total']}", None, when(s_path), cmd))
        if mpc:
            rows.append(("MPC per step, default run: median / max", f"{mpc['median_s']:.1f} / {mpc['max_s']:.1f} s", None,
                         when(s_path), "launch_scripts/bench_mpc.py DIR"))
    else:
        rows.append(("default run, 85 houses, MPC", "no recorded run (pass --run DIR)", None, "-", cmd))
    m_path = multinode_dir / "summary.json" if multinode_dir else None
    cmd = "launch_scripts/multinode.sh data/scenarios/ieee123_blackstart.yaml --nodes 4 --secure --out DIR"
    if m_path and m_path.exists():
        s = json.loads(m_path.read_text())
        rows.append(("default run over 4 namespace nodes, secured: restored load, start-up",
                     f"{s['restored_load_kwh']:.1f} kWh, {s['timing'].get('startup_since_launch_s', s['timing']['startup_s']):.1f} s", None, when(m_path), cmd))
    else:
        rows.append(("default run over 4 namespace nodes", "no recorded run (pass --multinode-run DIR)", None, "-", cmd))
    sweep = ROOT / "docs/sweep.csv"
    if sweep.exists():
        runs = list(csv.DictReader(sweep.open()))
        mpc_runs = [r for r in runs if r.get("controller", "mpc") == "mpc"]
        medians = [float(r["mpc_time_s"]) for r in mpc_runs if r.get("mpc_time_s")]
        maxima = [float(r["mpc_max_s"]) for r in mpc_runs if r.get("mpc_max_s")]
        violations = sum(ast.literal_eval(r["limit_violations"]).get("total", 0) for r in runs if r.get("limit_violations"))
        value = f"{len(runs)} runs, {violations}" + (
            f"; {min(medians):.1f}-{max(medians):.1f} / {max(maxima):.1f} s" if medians and maxima else "")
        rows.append(("GEI penetration sweep (docs/sweep.csv): violations, MPC per step median / max", value, None, when(sweep),
                     "launch_scripts/sweep.sh --penetrations 15,40,70,100 --seeds 1,2,3,4,5 --out DIR"))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", type=pathlib.Path, default=ROOT / "build/e2e_default_run", help="a recorded default run")
    ap.add_argument("--multinode-run", type=pathlib.Path, default=ROOT / "build/multinode_default_run",
                    help="a recorded multinode.sh default run (default: the test suite's, secured over 4 nodes)")
    ap.add_argument("--skip-runtime", action="store_true", help="without bench_runtime.sh (about a minute)")
    a = parse_args(ap)
    for exe in ("bench_powerflow", "bench_dynamics", "bench_house"):
        if not (BIN / exe).exists():
            print(f"bench_all.py: {BIN / exe} missing; run launch_scripts/setup.sh", file=sys.stderr)
            return 2
    try:
        rows = quick_rows(a.skip_runtime) + recorded_rows(a.run, a.multinode_run)
    except RuntimeError as e:
        print(f"bench_all.py: {e}", file=sys.stderr)
        return 1
    print(f"Performance on {os.cpu_count()} cores ({now()}); load = 1-minute load average before the benchmark")
    print()
    print("| figure | value | load | when | command |")
    print("|---|---|---|---|---|")
    for figure, value, ld, when, cmd in rows:
        print(f"| {figure} | {value} | {'-' if ld is None else f'{ld:.1f}'} | {when} | `{cmd}` |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
