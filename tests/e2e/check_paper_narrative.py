#!/usr/bin/env python3
"""Asserts the paper's black-start narrative on a recorded run of the default scenario
(100 % GEI, MPC): two islands from 51r and 89r at 09:00, every block energized before the
TG returns, the islands merged through S7, the TG resynchronized through S14 after 11:45,
zero limit violations and zero refused commands.

    check_paper_narrative.py [RUN_DIR]    (e.g. the folder launch_scripts/demo.sh wrote)

$GEI_E2E_RUN, when set, overrides RUN_DIR (to check another recorded run); with neither
it exits 77 (skipped). ctest runs it on the run e2e_default_run records.
"""
import csv
import json
import os
import pathlib
import sys


def main():
    arg = os.environ.get("GEI_E2E_RUN") or (sys.argv[1] if len(sys.argv) > 1 else None)
    if not arg:
        print("SKIP: no run folder (set GEI_E2E_RUN=DIR or pass DIR)")
        return 77
    run = pathlib.Path(arg)
    s = json.loads((run / "summary.json").read_text())
    failures = []

    def check(cond, msg):
        print(("ok   " if cond else "FAIL ") + msg)
        if not cond:
            failures.append(msg)

    check(s.get("controller") == "mpc", f"controller is the MPC ({s.get('controller')})")
    check(s.get("penetration") == 100, f"100 % GEI ({s.get('penetration')})")
    blocks = list(csv.DictReader(open(run / "blocks.csv")))
    first = [b for b in blocks if b["step"] == "0"]
    islands = {b["block"]: int(b["island"]) for b in first if b["energized"] == "1"}
    check(set(islands) == {"G1", "G2"} and islands["G1"] != islands["G2"],
          f"09:00: two islands, from 51r (G1) and 89r (G2): {islands}")
    tg_back = "11:45"
    at = s["block_energized_at"]
    late = {b: t for b, t in at.items() if b.startswith("B") and (t is None or t >= tg_back)}
    check(not late, f"every block B1-B11 energized before the TG returns at {tg_back} (late: {late})")
    sw = s["switch_closed_at"]
    check(sw.get("S7") is not None and sw["S7"] < tg_back, f"islands merged through S7 ({sw.get('S7')})")
    check(s.get("islands_merged_at") is not None, f"islands_merged_at recorded ({s.get('islands_merged_at')})")
    check(sw.get("S14") is not None and sw["S14"] >= tg_back, f"TG resynchronized through S14 after {tg_back} ({sw.get('S14')})")
    check(s.get("tg_synchronized_at") is not None and s["tg_synchronized_at"] >= tg_back,
          f"tg_synchronized_at after {tg_back} ({s.get('tg_synchronized_at')})")
    lv = s.get("limit_violations", {})
    check(lv.get("total", None) == 0, f"zero limit violations ({lv})")
    check(s.get("refused_commands") == 0, f"zero refused commands ({s.get('refused_commands')})")
    check(not s.get("absent_houses"), f"no absent houses ({len(s.get('absent_houses', []))})")
    print(f"{len(failures)} failed" if failures else "all of the paper's narrative holds")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
