#!/usr/bin/python3
"""Realized against planned GFM load steps, from runs' frequency_check.csv.

  launch_scripts/step_mismatch.py RUN_DIR [RUN_DIR...] [--min-kw 1.0]

For every MPC step and GFM off the TG whose planned step (planned_dp_kw: the plan's
output less the output GridState reported) is at least --min-kw in size, the ratio of the
realized step (dp_kw, from the simulated outputs) to the planned one. Prints per run and
over all runs: the count, the median, the 5th and 95th percentiles and the extremes of the
ratio, and the largest absolute difference, for GFMs alone in their island and for merged
islands apart (in a merged island the GFMs share the step by their droops, not as planned);
then every island's realized less planned output summed over its GFMs (all step sizes),
what the MPC's stated mismatch (mpc.mismatch_base_kw, mpc.mismatch_sigmas) bounds.
"""
import csv
import math
import pathlib
import statistics
import sys


def usage(code):
    print(__doc__.strip())
    sys.exit(code)


def parse(argv):
    runs, min_kw = [], 1.0
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in ("-h", "--help"):
            usage(0)
        elif a == "--min-kw":
            if i + 1 >= len(argv):
                print("step_mismatch.py: --min-kw needs a number (kW)", file=sys.stderr)
                sys.exit(2)
            try:
                min_kw = float(argv[i + 1])
            except ValueError:
                print(f"step_mismatch.py: --min-kw expects a number (kW), got '{argv[i + 1]}'", file=sys.stderr)
                sys.exit(2)
            i += 2
            continue
        elif a.startswith("-"):
            print(f"step_mismatch.py: unknown option '{a}' (expected --min-kw KW or --help)", file=sys.stderr)
            sys.exit(2)
        else:
            runs.append(pathlib.Path(a))
        i += 1
    if not runs:
        usage(2)
    return runs, min_kw


def samples(run, min_kw):
    path = run / "frequency_check.csv"
    if not path.exists():
        print(f"step_mismatch.py: {path} not found (expected a run folder)", file=sys.stderr)
        sys.exit(2)
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if rows and "planned_dp_kw" not in rows[0]:
        print(f"step_mismatch.py: {path} has no planned_dp_kw column (recorded by an older grid_sim)", file=sys.stderr)
        return []
    per_island = {}
    for r in rows:
        per_island.setdefault((r["step"], r["island"]), []).append(r)
    out = []
    for r in rows:
        planned = float(r["planned_dp_kw"]) if r["planned_dp_kw"] not in ("", "nan") else math.nan
        if r["tg_tied"] == "1" or not math.isfinite(planned) or abs(planned) < min_kw:
            continue
        merged = len(per_island[(r["step"], r["island"])]) > 1
        out.append((merged, float(r["dp_kw"]), planned))
    return out


def summary(label, xs):
    if not xs:
        print(f"  {label}: none")
        return
    ratios = sorted(real / plan for real, plan in xs)
    n = len(ratios)
    q = lambda p: ratios[min(n - 1, max(0, round(p * (n - 1))))]
    worst = max(abs(real - plan) for real, plan in xs)
    print(f"  {label}: {n} steps, realized/planned median {statistics.median(ratios):.3f}, "
          f"p5-p95 {q(0.05):.3f}-{q(0.95):.3f}, min-max {ratios[0]:.3f}-{ratios[-1]:.3f}, "
          f"largest difference {worst:.2f} kW")


def island_differences(run):
    """Realized less planned output summed over each island off the TG, per step (kW):
    what the stated mismatch (mpc.mismatch_base_kw and the passive houses' sigmas) bounds."""
    with open(run / "frequency_check.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    if rows and "planned_dp_kw" not in rows[0]:
        return []
    per_island = {}
    for r in rows:
        planned = float(r["planned_dp_kw"]) if r["planned_dp_kw"] not in ("", "nan") else math.nan
        if r["tg_tied"] == "1" or not math.isfinite(planned):
            continue
        per_island[(r["step"], r["island"])] = per_island.get((r["step"], r["island"]), 0.0) + float(r["dp_kw"]) - planned
    return list(per_island.values())


def differences(label, ds):
    if not ds:
        print(f"  {label}: none")
        return
    a = sorted(abs(d) for d in ds)
    print(f"  {label}: {len(a)} island steps, |realized - planned| median {statistics.median(a):.2f} kW, "
          f"p95 {a[min(len(a) - 1, round(0.95 * (len(a) - 1)))]:.2f} kW, max {a[-1]:.2f} kW")


def main(argv):
    runs, min_kw = parse(argv)
    every, every_d = [], []
    for run in runs:
        s = samples(run, min_kw)
        d = island_differences(run)
        every += s
        every_d += d
        print(run)
        summary("alone in its island", [(a, b) for m, a, b in s if not m])
        summary("merged island", [(a, b) for m, a, b in s if m])
        differences("island totals", d)
    if len(runs) > 1:
        print(f"all {len(runs)} runs")
        summary("alone in its island", [(a, b) for m, a, b in every if not m])
        summary("merged island", [(a, b) for m, a, b in every if m])
        differences("island totals", every_d)


if __name__ == "__main__":
    main(sys.argv[1:])
