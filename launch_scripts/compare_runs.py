#!/usr/bin/env python3
"""Do two recorded runs agree? Compares every CSV the recorder wrote and summary.json,
apart from the wall-clock fields (summary `wall_s`, `timing`, the MPC's `median_s` and
`max_s`), and prints the first differing row of each file that differs.

    compare_runs.py RUN_A RUN_B [--except-restarts] [--except-gap]

--except-restarts  also leave out summary `restarts` (a run with kills beside one without)
--except-gap       also leave out the MPC's reported gap: ControlPlan.csv's `value2` on its
                   `solve` rows and summary `mpc.max_gap`. The gap is measured against a
                   bound whose search stops on the clock (on the default scenario at
                   09:00-09:30, `bound_time_s`); the plan itself does not depend on it.
Exit code 0 when they agree, 1 when they differ, 2 on bad input.
"""
import argparse
import json
import pathlib
import sys

from cli import parse_args

WALL_SUMMARY = ("wall_s", "timing")
LAUNCHER_FILES = {"node_map.csv"}  # multinode.sh's, not the recorder's
WALL_MPC = ("median_s", "max_s")


def csv_lines(path, except_gap):
    lines = path.read_text().splitlines()
    if not except_gap or path.name != "ControlPlan.csv":
        return lines
    head = lines[0].split(",")
    kind, value2 = head.index("kind"), head.index("value2")
    out = [lines[0]]
    for line in lines[1:]:
        f = line.split(",")
        if f[kind] == "solve":
            f[value2] = "(gap)"
        out.append(",".join(f))
    return out


def summary_of(run, except_restarts, except_gap):
    s = json.loads((run / "summary.json").read_text())
    for key in WALL_SUMMARY + (("restarts",) if except_restarts else ()):
        s.pop(key, None)
    for key in WALL_MPC + (("max_gap",) if except_gap else ()):
        s.get("mpc", {}).pop(key, None)
    return s


def compare(a, b, except_restarts=False, except_gap=False, out=sys.stdout):
    """The list of differences (empty when the runs agree), each printed as found."""
    diffs = []
    names_a = {p.name for p in a.glob("*.csv")} - LAUNCHER_FILES
    names_b = {p.name for p in b.glob("*.csv")} - LAUNCHER_FILES
    for name in sorted(names_a ^ names_b):
        diffs.append(f"{name}: only in {a if name in names_a else b}")
    for name in sorted(names_a & names_b):
        la, lb = csv_lines(a / name, except_gap), csv_lines(b / name, except_gap)
        if la == lb:
            print(f"same     {name} ({len(la) - 1} rows)", file=out)
            continue
        row = next((i for i, (x, y) in enumerate(zip(la, lb)) if x != y), min(len(la), len(lb)))
        first_a = la[row] if row < len(la) else "(end of file)"
        first_b = lb[row] if row < len(lb) else "(end of file)"
        diffs.append(f"{name}: {len(la) - 1} vs {len(lb) - 1} rows; first difference at line {row + 1}:\n"
                     f"    {a.name}: {first_a}\n    {b.name}: {first_b}")
    sa, sb = summary_of(a, except_restarts, except_gap), summary_of(b, except_restarts, except_gap)
    for key in sorted(set(sa) | set(sb)):
        if sa.get(key) != sb.get(key):
            diffs.append(f"summary.json `{key}`: {json.dumps(sa.get(key))[:200]} vs {json.dumps(sb.get(key))[:200]}")
    if not names_a & names_b:
        diffs.append("no CSV file in common")
    for d in diffs:
        print("DIFFERS  " + d, file=out)
    return diffs


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run_a", type=pathlib.Path)
    p.add_argument("run_b", type=pathlib.Path)
    p.add_argument("--except-restarts", action="store_true")
    p.add_argument("--except-gap", action="store_true")
    args = parse_args(p)
    for r in (args.run_a, args.run_b):
        if not (r / "summary.json").is_file():
            print(f"compare_runs.py: {r} holds no summary.json: not a finished run folder", file=sys.stderr)
            return 2
    diffs = compare(args.run_a, args.run_b, args.except_restarts, args.except_gap)
    print(f"{len(diffs)} difference(s)" if diffs else "the two runs agree")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
