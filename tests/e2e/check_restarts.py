#!/usr/bin/env python3
"""Asserts, on the recorded default run that e2e_default_run makes with four kill -9 and
restarts (the Discovery Server in step 2's ranges phase, back after 7 s; house_38 before its
range at step 5, the utility before its plan at step 9, grid_sim once step 12's plan clock
is out, each back 2 s later), that each came back (the processes from their checkpoints)
and nothing was lost: the restart records saying so, no house absent, a
plan and every house's reading at every step, no recorder row twice, grid_sim's own files
with one row per step (and GFM or block).

    check_restarts.py RUN_DIR
"""
import collections
import csv
import json
import pathlib
import sys


def main():
    run = pathlib.Path(sys.argv[1])
    s = json.loads((run / "summary.json").read_text())
    failures = []

    def check(cond, msg):
        print(("ok   " if cond else "FAIL ") + msg)
        if not cond:
            failures.append(msg)

    rs = {r["who"]: r for r in s.get("restarts", [])}
    check(sorted(rs) == ["grid_sim", "house_38", "utility"],
          f"three restarts recorded, grid_sim, house_38 and the utility: {s.get('restarts')}")
    check("checkpoint after step 4" in rs.get("house_38", {}).get("said", ""), f"house_38 from its checkpoint after step 4: {rs.get('house_38')}")
    check("checkpoint after step 8" in rs.get("utility", {}).get("said", ""), f"the utility from its checkpoint after step 8: {rs.get('utility')}")
    check(rs.get("grid_sim", {}).get("said") == "resumed after step 11", f"grid_sim resumed after step 11: {rs.get('grid_sim')}")
    log = (run / "logs/restarts.log").read_text() if (run / "logs/restarts.log").exists() else ""
    check(log.count("restarted (1)") == 4, f"restarts.log names all four: {log!r}")
    check("discovery server killed at step 2 in its ranges phase" in log and "discovery server restarted (1) after 7 s" in log,
          f"restarts.log: the Discovery Server killed in step 2's ranges phase and back after 7 s: {log!r}")
    check(not s.get("absent_houses"), f"no house absent: {s.get('absent_houses')}")
    steps = s["steps"]
    plans = collections.Counter(int(r["step"]) for r in csv.DictReader(open(run / "ControlPlan.csv")))
    check(sorted(plans) == list(range(steps)), f"a plan at each of the {steps} steps: {sorted(plans)}")
    meter = [(int(r["step"]), r["house_id"]) for r in csv.DictReader(open(run / "MeterReading.csv"))]
    check(len(meter) == len(set(meter)), "no MeterReading row twice")
    check(len(meter) == steps * s["houses"], f"every house's reading at every step: {len(meter)} of {steps * s['houses']}")
    ranges = [(r["step"], r["house_id"], r["interval"]) for r in csv.DictReader(open(run / "FlexibilityRange.csv"))]
    check(len(ranges) == len(set(ranges)), "no FlexibilityRange row twice")
    lines = (run / "houses/house_38/log.csv").read_text().splitlines()
    check(len(lines) == 1 + steps, f"house_38's private log holds all {steps} steps: {len(lines) - 1} rows")
    for name, keys in (("GridState.csv", ()), ("GridEvents.csv", ()), ("gfm.csv", ("gfm",)), ("blocks.csv", ("block",))):
        rows = [(int(r["step"]),) + tuple(r[k] for k in keys) for r in csv.DictReader(open(run / name))]
        per_step = collections.Counter(k[0] for k in rows)
        check(len(rows) == len(set(rows)) and sorted(per_step) == list(range(steps)) and len(set(per_step.values())) == 1,
              f"{name}: every step once per {'/'.join(keys) or 'step'}, none twice ({len(rows)} rows, {len(per_step)} steps)")
    check(s.get("second_utility_samples") == 0, f"the restarted utility is no second utility ({s.get('second_utility_samples')})")
    print(f"{len(failures)} failed" if failures else "every restart came back from its checkpoint, nothing lost")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
