#!/usr/bin/python3
"""Scale benchmark: the default scenario with 1, 2, 4 (8) houses per load bus, over
multinode.sh nodes (at most 90 houses a node), printing per size: start-up until every
participant matched, per-phase coordination overhead (passive houses, greedy: the
runtime's own cost), the MPC's model size and per-step times (100 % GEI, MPC), the
summed peak proportional set size of every process (PSS, /proc/PID/smaps_rollup, so that
shared library pages count once), house CPU per step and whole-run wall time.
Prints its figures and asserts nothing. Needs root (network namespaces).

  launch_scripts/bench_scale.sh [--sizes 1,2,4] [--out DIR] [--bin DIR] [--only coordination|mpc]
                                [--discovery server|unicast] [--secure]
"""
import argparse
import json
import math
import os
import pathlib
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "launch_scripts"))
from bench_runtime import cpu_s, memory_monitors, phase_figures, procs_of  # noqa: E402
from cli import parse_args  # noqa: E402

HOUSES_PER_NODE = 90


def pss_kb(pid):
    try:
        for line in open(f"/proc/{pid}/smaps_rollup"):
            if line.startswith("Pss:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def scenario(k, out_dir, changes):
    base = out_dir / f"x{k}.yaml"
    subprocess.run([sys.executable, str(ROOT / "launch_scripts/make_scaled_scenario.py"), "--houses-per-bus", str(k),
                    "--out", str(base)], check=True, stdout=subprocess.DEVNULL)
    text = base.read_text()
    for old, new in changes:
        if not re.search(old, text, flags=re.M):
            sys.exit(f"bench_scale: '{old}' not in {base}")
        text = re.sub(old, new, text, flags=re.M)
    path = out_dir / f"x{k}_{abs(hash(tuple(changes))) % 10000}.yaml"
    path.write_text(text)
    return path


def stepping(out):
    """Whether grid_sim has begun its steps (every participant ready)."""
    try:
        return "all participants ready" in (out / "logs/grid_sim.log").read_text()
    except OSError:
        return False


def run(sc, out, nodes, binary, how, every_s, idle_once_stepping):
    """One multinode run, sampling each process's PSS and each house's CPU every `every_s`
    seconds. Reading smaps_rollup walks a process's page tables: a pass over 343 processes
    takes ~0.3 s of CPU, which lands inside whichever steps it meets (perf: ~5 ms of CPU a
    phase at a sample every 3 s). So the coordination runs sample every 3 s, and with
    `idle_once_stepping`, once the steps begin (memory is about flat by then), under
    SCHED_IDLE, when a CPU has nothing else to do; the run it samples was started before and
    keeps the normal policy. The MPC run samples at normal priority: its house CPU figure needs
    the last samples, which an idle sampler would miss while the houses' last operation keeps
    both cores busy."""
    cmd = [str(ROOT / "launch_scripts/multinode.sh"), str(sc), "--nodes", str(nodes), "--out", str(out), "--bin", str(binary), *how]
    t0 = time.time()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    peak_pss, house_cpu = {}, {}
    idle = False
    try:
        while p.poll() is None:
            for i, pid in enumerate(procs_of(out)):
                if idle_once_stepping and not idle and i % 20 == 0 and stepping(out):
                    os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
                    idle = True
                peak_pss[pid] = max(peak_pss.get(pid, 0), pss_kb(pid))
                c = cpu_s(pid)
                try:
                    is_house = b"gei_agent" in pathlib.Path(f"/proc/{pid}/cmdline").read_bytes()
                except OSError:
                    is_house = False
                if c is not None and is_house:
                    house_cpu[pid] = c
            time.sleep(every_s)
    finally:
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    wall = time.time() - t0
    s = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else None
    return p.returncode, wall, s, sum(peak_pss.values()), len(peak_pss), house_cpu


def loadavg():
    return open("/proc/loadavg").read().split()[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="1,2,4", help="houses per load bus, comma separated (1..6)")
    ap.add_argument("--out", type=pathlib.Path, help="keep the runs here (default: a temporary folder, removed at the end unless a run failed)")
    ap.add_argument("--bin", type=pathlib.Path, default=ROOT / "build/bin", help="the executables")
    ap.add_argument("--only", choices=("coordination", "mpc"), help="one of the two runs per size")
    ap.add_argument("--discovery", choices=("server", "unicast"), default="server",
                    help="multinode.sh --discovery: the Discovery Server, or unicast with the houses grouped on the hubs")
    ap.add_argument("--secure", action="store_true", help="multinode.sh --secure (unicast discovery, DDS Security)")
    a = parse_args(ap)
    try:
        sizes = [int(x) for x in a.sizes.split(",")]
    except ValueError:
        ap.error(f"--sizes expects integers separated by commas, got '{a.sizes}'")
    if any(not 1 <= k <= 6 for k in sizes):
        # 8 per bus (680 houses) is past the 512 houses the IDL sequences and the keyed
        # topics' instance limits hold (idl/GeiTopics.idl, data/dds/gei_qos.xml).
        ap.error("--sizes: each size must be in 1..6 (at most 512 houses: IDL and QoS instance limits)")
    if os.geteuid() != 0:
        print("bench_scale: needs root (multinode.sh makes network namespaces)", file=sys.stderr)
        return 2
    out = a.out or pathlib.Path(tempfile.mkdtemp(prefix="gei_scale_"))
    out.mkdir(parents=True, exist_ok=True)
    how = ["--secure"] if a.secure else ["--discovery", a.discovery]
    print(f"bench_scale: {time.strftime('%Y-%m-%d %H:%M')}, {os.cpu_count()} cores, load {loadavg()}; "
          f"{'secured' if a.secure else a.discovery + ' discovery'}; runs in {out}")
    monitors = memory_monitors()
    if monitors:
        print(f"bench_scale: {monitors}")
    # A temporary folder goes at the end unless a run failed (its logs are then kept).
    failed = []
    try:
        measure(a, sizes, out, how, failed)
    finally:
        if a.out is None and not failed:
            shutil.rmtree(out, ignore_errors=True)
        elif failed:
            print(f"bench_scale: kept {out} for the failed run(s)")
    print(f"bench_scale: done, load {loadavg()}")
    return 1 if failed else 0


def measure(a, sizes, out, how, failed):
    for k in sizes:
        houses = 85 * k
        nodes = 1 + math.ceil(houses / HOUSES_PER_NODE)
        print(f"{houses} houses ({k} per load bus), {nodes} nodes")
        if a.only in (None, "coordination"):
            sc = scenario(k, out, [(r"^gei_penetration_pct: .*$", "gei_penetration_pct: 0"), (r"^controller: .*$", "controller: greedy")])
            rc, wall, s, pss, n, _ = run(sc, out / f"coord_x{k}", nodes, a.bin, how, every_s=3.0, idle_once_stepping=True)
            if rc != 0 or s is None:
                print(f"  coordination run failed (exit code {rc}); logs in {out / f'coord_x{k}'}")
                failed.append(k)
            else:
                per = ", ".join(f"{name} {phase_figures(s, name)}" for name in ("ranges", "plan", "operation"))
                t = s["timing"]
                print(f"  passive houses, greedy: start-up {t['startup_since_launch_s']:.1f} s from grid_sim's launch "
                      f"({t['startup_s']:.1f} s after its own set-up); per phase and step: {per}; "
                      f"{n} processes, PSS {pss / 1024 / 1024:.2f} GiB; wall {wall:.0f} s; absent {len(s['absent_houses'])}")
        if a.only in (None, "mpc"):
            sc = scenario(k, out, [(r"^gei_penetration_pct: .*$", "gei_penetration_pct: 100"), (r"^controller: .*$", "controller: mpc")])
            run_dir = out / f"mpc_x{k}"
            rc, wall, s, pss, n, cpu = run(sc, run_dir, nodes, a.bin, how, every_s=0.5, idle_once_stepping=False)
            if rc != 0 or s is None:
                print(f"  MPC run failed (exit code {rc}); logs in {run_dir}")
                failed.append(k)
                continue
            size = ""
            log = run_dir / "logs/utility.log"
            m = re.findall(r"rows (\d+), columns (\d+), integers (\d+)", log.read_text()) if log.exists() else []
            if m:
                rows_, cols, ints = (max(int(x[i]) for x in m) for i in range(3))
                size = f"MILP up to {rows_} rows, {cols} columns, {ints} integers; "
            mpc = s.get("mpc", {})
            hs = sorted(cpu.values())
            per_step = statistics.median(hs) / s["steps"] * 1000 if hs else float("nan")
            print(f"  100 % GEI, MPC: start-up {s['timing']['startup_since_launch_s']:.1f} s; {size}per step median {mpc.get('median_s', float('nan')):.1f} s, "
                  f"max {mpc.get('max_s', float('nan')):.1f} s; house CPU {per_step:.0f} ms per step (median); "
                  f"{n} processes, PSS {pss / 1024 / 1024:.2f} GiB; wall {wall:.0f} s; restored {s['restored_load_kwh']:.1f} kWh; "
                  f"violations {s['limit_violations']['total']}; absent {len(s['absent_houses'])}")


if __name__ == "__main__":
    sys.exit(main())
