#!/usr/bin/python3
"""The MPC's solver figures from recorded runs: model size, per-step solve time (median,
max) and gap, read from each run's utility log and summary.json.

    bench_mpc.py RUN_DIR [RUN_DIR ...]
    bench_mpc.py --optimum RUN_DIR [--limit SECONDS]

The second form needs a run made with `--utility-opt --snapshots`: it solves each step's
snapshot again with the full MILP alone (`utility_controller plan --full-model`, default
limit 300 s, gap 0.1 %) and prints the run's plan against that MILP's proven bound, i.e.
how far from optimal the two-stage plans were (the run's own gap is against the looser
bounds it can afford within a step).

Each RUN_DIR is a folder run_scenario.sh wrote with the MPC controller. The solve time is
the whole planStep (block-level MILP, network LP check, and the full MILP when it runs;
"start kept": steps where too little time was left for it and the best checked start was
the plan).
"""
import argparse
import json
import pathlib
import re
import statistics
import subprocess
import sys

from cli import parse_args

LINE = re.compile(r"step (\d+) mpc: milp (\w+): rows (\d+), columns (\d+), integers (\d+), time ([0-9.e+-]+) s, "
                  r"gap ([0-9.e+-]+) %, nodes \d+, objective ([0-9.e+-]+)")
PLAN = re.compile(r"^milp (\w+): .*time ([0-9.e+-]+) s, gap ([0-9.e+-]+) %, nodes \d+, objective ([0-9.e+-]+)")
ROOT = pathlib.Path(__file__).resolve().parents[1]
FULL = re.compile(r"step (\d+) mpc: milp start:")  # the network check failed: the full model's turn
# ... but too little of the step's limit was left for the full MILP: the best start is the plan
SKIPPED = re.compile(r"step (\d+) mpc: milp \w+: .*less than min_full_milp_s")


def summarize(run):
    log = run / "logs" / "utility.log"
    if not log.is_file():
        raise SystemExit(f"bench_mpc.py: {log} not found (expected a run_scenario.sh folder)")
    steps, full, skipped = {}, set(), set()
    for line in log.read_text().splitlines():
        m = LINE.search(line)
        if m:
            steps[int(m.group(1))] = dict(status=m.group(2), rows=int(m.group(3)), columns=int(m.group(4)),
                                          integers=int(m.group(5)), time_s=float(m.group(6)),
                                          gap=float(m.group(7)), objective=float(m.group(8)))
        f = FULL.search(line)
        if f:
            full.add(int(f.group(1)))
        k = SKIPPED.search(line)
        if k:
            skipped.add(int(k.group(1)))
    if not steps:
        raise SystemExit(f"bench_mpc.py: no MPC solve lines in {log} (was the controller the MPC?)")
    s = json.loads((run / "summary.json").read_text()) if (run / "summary.json").is_file() else {}
    times = [v["time_s"] for v in steps.values()]
    gaps = [v["gap"] for v in steps.values()]
    first = steps[min(steps)]
    return dict(run=run.name, penetration=s.get("penetration"), gei_houses=s.get("gei_houses"),
                rows=first["rows"], columns=first["columns"], integers=max(v["integers"] for v in steps.values()),
                solves=len(steps), median_s=statistics.median(times), max_s=max(times),
                gap_max_pct=max(gaps), gap_final_pct=steps[max(steps)]["gap"],
                full_milp_steps=len(full - skipped), start_kept_steps=len(skipped), wall_s=s.get("wall_s"))


def online_steps(run):
    steps = {}
    for line in (run / "logs" / "utility.log").read_text().splitlines():
        m = LINE.search(line)
        if m:
            steps[int(m.group(1))] = dict(objective=float(m.group(8)), gap=float(m.group(7)), time_s=float(m.group(6)))
    return steps


def optimum(run, limit_s):
    snaps = sorted((run / "snapshots").glob("step_*.json"), key=lambda p: int(p.stem.split("_")[1]))
    if not snaps:
        raise SystemExit(f"bench_mpc.py: no snapshots in {run}/snapshots (run it with --utility-opt --snapshots)")
    online = online_steps(run)
    exe = ROOT / "build/bin/utility_controller"
    print(f"{run.name}: the run's plans against the full MILP alone (limit {limit_s:.0f} s, gap 0.1 %)")
    print(f"{'step':>4s} {'plan':>9s} {'run gap %':>9s} {'full MILP':>9s} {'status':>10s} {'s':>6s} {'bound':>9s} "
          f"{'plan below bound %':>18s}")
    worst = 0.0
    for snap in snaps:
        k = int(snap.stem.split("_")[1])
        if k not in online:
            continue
        out = subprocess.run([str(exe), "plan", "--snapshot", str(snap), "--out", "/dev/null", "--full-model",
                              "--time-limit", str(limit_s), "--gap", "0.001"], capture_output=True, text=True)
        m = PLAN.search(out.stdout.splitlines()[0] if out.stdout else "")
        if out.returncode != 0 or not m:
            print(f"{k:4d} plan failed: {out.stderr.strip() or out.stdout[:200]}")
            continue
        obj, gap = float(m.group(4)), float(m.group(3)) / 100.0
        bound = obj * (1.0 + gap)  # the full MILP's bound (gap is relative to its objective)
        plan = online[k]["objective"]
        below = 100.0 * (max(bound, plan) - plan) / abs(plan)
        worst = max(worst, below)
        print(f"{k:4d} {plan:9.2f} {online[k]['gap']:9.3f} {obj:9.2f} {m.group(1):>10s} {float(m.group(2)):6.1f} "
              f"{bound:9.2f} {below:18.3f}", flush=True)
    print(f"worst: the run's plan {worst:.3f} % below the full MILP's bound")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dirs", nargs="*", type=pathlib.Path, metavar="RUN_DIR", help="run folders to summarize")
    ap.add_argument("--optimum", type=pathlib.Path, metavar="RUN_DIR",
                    help="solve this run's snapshots again with the full MILP alone")
    ap.add_argument("--limit", type=float, metavar="SECONDS", help="the full MILP's time limit (default 300)")
    a = parse_args(ap, argv)
    if a.optimum is not None:
        if a.run_dirs:
            ap.error("--optimum takes one RUN_DIR and no others")
        return optimum(a.optimum, 300.0 if a.limit is None else a.limit)
    if a.limit is not None:
        ap.error("--limit goes with --optimum")
    if not a.run_dirs:
        ap.error("expected RUN_DIR [RUN_DIR ...] or --optimum RUN_DIR")
    rows = [summarize(run) for run in a.run_dirs]
    print(f"{'run':28s} {'GEI %':>6s} {'rows':>6s} {'cols':>6s} {'ints':>5s} {'solves':>6s} "
          f"{'median s':>8s} {'max s':>6s} {'max gap %':>9s} {'final gap %':>11s} {'full MILP':>9s} {'start kept':>10s} {'wall s':>7s}")
    for r in rows:
        print(f"{r['run'][:28]:28s} {r['penetration'] or 0:6.0f} {r['rows']:6d} {r['columns']:6d} {r['integers']:5d} "
              f"{r['solves']:6d} {r['median_s']:8.2f} {r['max_s']:6.2f} {r['gap_max_pct']:9.3f} "
              f"{r['gap_final_pct']:11.3f} {r['full_milp_steps']:9d} {r['start_kept_steps']:10d} {r['wall_s'] or 0:7.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
