#!/usr/bin/python3
"""Writes a variant of a scenario with K houses per load bus and its sources scaled by K.

  launch_scripts/make_scaled_scenario.py --houses-per-bus K [--scenario FILE] --out FILE

Every house of the scenario becomes K houses on its bus with its phases: the first keeps
its id, copy j (1..K-1) gets id + j * STRIDE, STRIDE the smallest power of ten above the
largest id. The GFMs' ratings and energies, the PVs' ratings and the TG's rating are
multiplied by K, so that it stays the same restoration problem K times larger (the feeder's
impedances are not scaled: voltage drops grow with the load). Paths in the scenario
(feeder, profiles_dir) are rewritten relative to the output file. Exit 2 on bad input.
"""
import argparse
import math
import os
import pathlib
import sys

import yaml

from cli import parse_args

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "data/scenarios/ieee123_blackstart.yaml"


def die(msg):
    print(f"make_scaled_scenario.py: {msg}", file=sys.stderr)
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--houses-per-bus", type=int, required=True, metavar="K", help="houses per load bus (1-8)")
    ap.add_argument("--scenario", type=pathlib.Path, default=DEFAULT, help="the scenario to scale (default: the default scenario)")
    ap.add_argument("--out", type=pathlib.Path, required=True, help="the scenario file to write")
    a = parse_args(ap)
    k = a.houses_per_bus
    if not 1 <= k <= 8:
        die(f"--houses-per-bus expects an integer in 1..8, got {k}")
    try:
        sc = yaml.safe_load(a.scenario.read_text())
    except (OSError, yaml.YAMLError) as e:
        die(f"cannot read the scenario '{a.scenario}': {e}")
    if not isinstance(sc, dict) or not isinstance(sc.get("houses"), list) or not sc["houses"]:
        die(f"'{a.scenario}' has no houses list")
    src_dir = a.scenario.resolve().parent
    out_dir = a.out.resolve().parent
    for key in ("feeder", "profiles_dir"):
        if key in sc:
            sc[key] = os.path.relpath(src_dir / str(sc[key]), out_dir)

    ids = [int(h["id"]) for h in sc["houses"]]
    stride = 10 ** (int(math.log10(max(ids))) + 1)
    houses = []
    for j in range(k):
        for h in sc["houses"]:
            houses.append({**h, "id": int(h["id"]) + j * stride})
    sc["houses"] = houses
    for g in sc.get("gfms") or []:
        for key in ("s_rated_kva", "e_max_kwh"):
            if key in g:
                g[key] = g[key] * k
    for pv in sc.get("pvs") or []:
        pv["p_rated_kw"] = pv["p_rated_kw"] * k
    if "transmission_grid" in sc and "s_rated_kva" in sc["transmission_grid"]:
        sc["transmission_grid"]["s_rated_kva"] *= k
    sc["name"] = f"{sc.get('name', 'scenario')}_x{k}"
    header = (f"# {a.scenario.name} with {k} houses per load bus ({len(houses)} houses) and its sources\n"
              f"# scaled by {k}; written by launch_scripts/make_scaled_scenario.py --houses-per-bus {k}\n")
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(header + yaml.safe_dump(sc, sort_keys=False, default_flow_style=None, width=120))
    print(f"{a.out}: {len(houses)} houses, GFMs and PVs x{k}")


if __name__ == "__main__":
    main()
