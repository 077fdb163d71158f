#!/usr/bin/python3
"""Prints a run's summary.json in a few lines: print_summary.py RUN_DIR"""
import argparse
import json
import pathlib
import sys

from cli import parse_args


def print_summary(run):
    s = json.loads((run / "summary.json").read_text())
    blocks = {b: t for b, t in s["block_energized_at"].items() if b.startswith("B")}
    done = [t for t in blocks.values() if t]
    print(f"{s['scenario']}: {s['houses']} houses ({s['gei_houses']} with GEI), controller {s.get('controller', '?')}, "
          f"{s['steps']} steps in {s['wall_s']:.1f} s")
    print(f"  blocks energized: {len(done)}/{len(blocks)}" + (f", last at {max(done)}" if done else ""))
    print(f"  switches closed: " + ", ".join(f"{k} {v}" for k, v in sorted(s["switch_closed_at"].items(),
                                                                          key=lambda kv: (kv[1] is None, kv[1] or ""))
                                                  if v))
    print(f"  TG resynchronized at: {s['tg_synchronized_at']}")
    print(f"  houses restored per step: {' '.join(map(str, s['houses_restored']))}")
    print(f"  restored load: {s['restored_load_kwh']:.1f} kWh; refused commands: {s['refused_commands']}; "
          f"absent houses: {len(s['absent_houses'])}")
    for key in ("limit_violations", "max_rocof_hz_per_s", "min_frequency_hz", "voltage_min_pu", "voltage_max_pu"):
        if key in s:
            print(f"  {key}: {s[key]}")
    report = run / "report.html"
    if report.exists():
        print(f"  report: {report}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split(":")[0])
    ap.add_argument("run_dir", type=pathlib.Path, help="a folder run_scenario.sh wrote")
    a = parse_args(ap, argv)
    if not (a.run_dir / "summary.json").is_file():
        print(f"print_summary.py: {a.run_dir / 'summary.json'} not found", file=sys.stderr)
        return 2
    print_summary(a.run_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
