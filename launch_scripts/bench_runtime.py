#!/usr/bin/python3
"""Runtime benchmark: coordination overhead, start-up, wall time, memory and idle CPU of
the whole co-simulation with all ~85 house processes. Prints its figures; asserts nothing.

Coordination overhead is measured with passive houses and the greedy baseline (no model
compute), so each phase's wall time is the protocol's own cost.
"""
import json
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "data/scenarios/ieee123_blackstart.yaml"
CLK = os.sysconf("SC_CLK_TCK")
SCRATCH = []  # folders removed at the end when every run went well (kept for a look otherwise)


def variant(changes):
    text = DEFAULT.read_text().replace("../ieee123/", str(ROOT / "data/ieee123") + "/")
    text = text.replace("profiles_dir: ..", f"profiles_dir: {ROOT / 'data'}")
    for old, new in changes:
        assert old in text, old
        text = text.replace(old, new)
    SCRATCH.append(pathlib.Path(tempfile.mkdtemp(prefix="gei_bench_")))
    path = SCRATCH[-1] / "scenario.yaml"
    path.write_text(text)
    return path


def procs_of(out_dir):
    """PIDs of the processes of one run (their command line names its folder)."""
    pids = []
    for p in pathlib.Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            cmd = (p / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if str(out_dir) in cmd and ("grid_sim" in cmd or "gei_agent" in cmd or "utility_controller" in cmd) \
                and "run_scenario" not in cmd:
            pids.append(int(p.name))
    return pids


def status_kb(pid, field):
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith(field + ":"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def cpu_s(pid):
    try:
        f = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12])) / CLK
    except OSError:
        return None


def run(scenario, domain, watch_idle=False, secure=False):
    out = pathlib.Path(tempfile.mkdtemp(prefix="gei_bench_run_"))
    SCRATCH.append(out)
    cmd = [str(ROOT / "launch_scripts/run_scenario.sh"), str(scenario), "--out", str(out), "--domain", str(domain)]
    if secure:
        cmd.append("--secure")
    t0 = time.time()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    peak = {}
    idle = None
    while p.poll() is None:
        pids = procs_of(out)
        for pid in pids:
            peak[pid] = max(peak.get(pid, 0), status_kb(pid, "VmHWM"))
        log = out / "logs/grid_sim.log"
        if watch_idle and idle is None and log.exists() and "step 2/" in log.read_text():
            # Between steps (pacing): total CPU of every process over 3 s.
            a = {pid: cpu_s(pid) for pid in pids}
            time.sleep(3.0)
            b = {pid: cpu_s(pid) for pid in pids}
            idle = sum(b[x] - a[x] for x in pids if a[x] is not None and b[x] is not None) / 3.0
        time.sleep(0.2)
    wall = time.time() - t0
    summary = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else None
    return p.returncode, wall, summary, sum(peak.values()), len(peak), idle, out


def coordination(secure):
    """The coordination figures of one run with passive houses and the greedy baseline."""
    label = "secured (--secure)" if secure else "plain"
    print(f"bench_runtime: default scenario, 85 passive houses, greedy baseline (coordination only), {label}")
    sc = variant([("gei_penetration_pct: 100", "gei_penetration_pct: 0"), ("controller: mpc ", "controller: greedy ")])
    rc, wall, s, rss_kb, n, _, out = run(sc, 52 if secure else 150, secure=secure)
    if s is None:
        print(f"  run failed (exit code {rc}); logs in {out}/logs")
        return None
    if s["absent_houses"]:
        print(f"  {len(s['absent_houses'])} of {s['houses']} houses never matched within the start-up deadline "
              f"({s['timing']['startup_s']:.0f} s); the figures below are of the rest")
    return rc, wall, s, rss_kb, n, out, secure


def main():
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        print("usage: bench_runtime.sh [--secure]   (--secure: the coordination run again with DDS Security, beside the plain one)")
        return 0
    if len(sys.argv) > 1 and sys.argv[1] != "--secure" or len(sys.argv) > 2:
        print(f"bench_runtime: unknown option {' '.join(sys.argv[1:])!r} (expected --secure or nothing)", file=sys.stderr)
        return 2
    secure = len(sys.argv) > 1
    modes = [False, True] if secure else [False]
    monitors = memory_monitors()
    if monitors:
        print(f"bench_runtime: {monitors}")
    for mode in modes:
        got = coordination(mode)
        if got is None:
            return 1
        report(*got)
    measured = [idle(mode) for mode in modes]
    return 0 if all(measured) else 1


def memory_monitors():
    """A line on the kernel's DAMON monitors that are running ('' when none). One that
    samples physical memory clears the accessed bit of every mapping of each page it samples;
    at 340 houses, which all map the same library pages, the steps it meets (about one in
    five) take 30-110 ms more (docs/performance.md). Said beside the figures: it is the
    machine's cost, not the runtime's."""
    found = []
    for k in sorted(pathlib.Path("/sys/kernel/mm/damon/admin/kdamonds").glob("[0-9]*")):
        try:
            if (k / "state").read_text().strip() != "on":
                continue
            ops = [c.read_text().strip() for c in sorted(k.glob("contexts/[0-9]*/operations"))]
        except OSError:
            continue
        found.append(f"kdamond.{k.name} ({', '.join(ops) or '?'})")
    if not found:
        return ""
    return (f"the kernel's DAMON monitor is on ({', '.join(found)}): the steps its sampling meets are slower "
            "(docs/performance.md)")


def phase_figures(s, name):
    """One phase's wall time per step: the mean over the run (the benchmark's figure), and
    from the step-by-step times the median, the first step (which carries one-time costs:
    first samples, first files) and the slowest."""
    mean = 1000 * s["timing"]["phase_wall_s"][name] / s["steps"]
    per = s["timing"].get("phase_step_ms", {}).get(name, [])
    if not per:
        return f"{mean:.1f} ms"
    return f"{mean:.1f} ms (median {statistics.median(per):.1f}, first step {per[0]:.1f}, slowest {max(per):.1f})"


def report(rc, wall, s, rss_kb, n, out, secure):
    steps = s["steps"]
    print(f"  processes: {n} (grid_sim, utility, {s['houses']} houses)" + ("" if secure else " + discovery server"))
    print(f"  all participants matched and ready: {s['timing']['startup_since_launch_s']:.2f} s after grid_sim's launch "
          f"({s['timing']['startup_s']:.2f} s after its own set-up)")
    for name in ("ranges", "plan", "operation"):
        print(f"  phase '{name}': {phase_figures(s, name)} per step (barrier round trip)")
    t = s["timing"]
    if "steps_wall_s" in t:
        # Everything a step costs but the physics: the phases, the MeterStatus and GridState
        # writes between them, the recorder's wait for the last samples and its files.
        print(f"  whole step less physics: {1000 * (t['steps_wall_s'] - t['physics_s']) / steps:.1f} ms per step "
              f"(physics {1000 * t['physics_s'] / steps:.1f} ms)")
    print(f"  whole run: {wall:.1f} s wall ({steps} steps; grid_sim says {s['wall_s']:.1f} s)")
    print(f"  summed peak RSS of all processes: {rss_kb / 1024 / 1024:.2f} GiB")


def idle(secure):
    print(f"bench_runtime: idle CPU between steps (pacing 6 s per step, 4 steps), {'secured' if secure else 'plain'}")
    sc = variant([("gei_penetration_pct: 100", "gei_penetration_pct: 0"), ("controller: mpc ", "controller: greedy "),
                  ('end: "13:00"', 'end: "10:00"'),
                  ("pacing_s: 0 ", "pacing_s: 6 ")])
    rc, wall, s, _, n, cpu, out = run(sc, 53 if secure else 151, watch_idle=True, secure=secure)
    if cpu is not None:
        print(f"  summed CPU of {n} processes while idle: {100 * cpu:.0f} % of one core")
    else:
        print(f"  idle CPU not measured (exit code {rc}); logs in {out}/logs")
    return cpu is not None


if __name__ == "__main__":
    rc = main()
    if rc == 0:
        for d in SCRATCH:
            shutil.rmtree(d, ignore_errors=True)
    sys.exit(rc)
