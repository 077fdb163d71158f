#!/usr/bin/env python3
"""The CI's default run with four kill -9 and restarts (e2e_default_run: the Discovery
Server, house_38, the utility, grid_sim) against the CI's fault-free default run
(multinode_default: secured, over four network namespaces): every CSV the recorder wrote
and the summary are equal apart from wall-clock fields, the restart records and the MPC's
reported gap. So neither the restarts nor security nor the nodes change a result.

The gap may differ, and only it: at 09:00-09:30 it is measured against the switching
bound, whose search stops on the clock (`bound_time_s`); no plan depends on it. Every
stage that makes the plan (the block-level MILP, its pickup pass, the network LP or
pickups MILP, the full MILP) must end on its own (optimal) for the plans to be equal:
a stage stopped by its time limit takes the incumbent it had, which depends on the
machine's speed at that moment. Each such stop is printed, so that a difference it caused
is told apart from one a restart caused.

    check_same_as_fault_free.py KILL_RUN FAULT_FREE_RUN
"""
import pathlib
import re
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "launch_scripts"))
from compare_runs import compare  # noqa: E402

STAGE = re.compile(r"\b(time_limit|not started)\b")  # how describe() and planStep say it


def clock_stops(run):
    """The utility's plan stages that stopped on the clock (the switching bound aside)."""
    log = run / "logs/utility.log"
    if not log.is_file():
        return []
    return [line.strip() for line in log.read_text().splitlines()
            if " mpc: " in line and "switching bound" not in line and STAGE.search(line)]


def main():
    kill_run, fault_free = (pathlib.Path(a) for a in sys.argv[1:3])
    for r in (kill_run, fault_free):
        if not (r / "summary.json").is_file():
            print(f"FAIL {r} holds no finished run (no summary.json)")
            return 1
    stops = {r: clock_stops(r) for r in (kill_run, fault_free)}
    for r, lines in stops.items():
        for line in lines:
            print(f"note {r.name}: a plan stage stopped on the clock: {line}")
    diffs = compare(kill_run, fault_free, except_restarts=True, except_gap=True)
    if diffs:
        why = " (a plan stage stopped on the clock above: its incumbent depends on timing)" if any(stops.values()) else ""
        print(f"FAIL {len(diffs)} difference(s) between the run with restarts and the fault-free run{why}")
        return 1
    print("the run with four restarts equals the fault-free secured four-node run, apart from the gap")
    return 0


if __name__ == "__main__":
    sys.exit(main())
