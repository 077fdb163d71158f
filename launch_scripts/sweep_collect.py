#!/usr/bin/python3
"""Helpers of launch_scripts/sweep.sh.

    sweep_collect.py variant BASE.yaml OUT.yaml PENETRATION CONTROLLER SEED
        a copy of the scenario with gei_penetration_pct, controller and seed set, and its
        relative feeder/profiles_dir paths made absolute (they are relative to the file)
    sweep_collect.py row SWEEP.csv RUN_DIR PENETRATION CONTROLLER SEED RC
        appends the run's line to SWEEP.csv (header first when new); RC is run_scenario's code
    sweep_collect.py figures SWEEP_DIR
        renders the sweep figures into SWEEP_DIR/figures
    sweep_collect.py table SWEEP_DIR [CONTROLLER]
        prints the per-penetration table of docs/experiments.md (markdown) for one
        controller (default mpc), from SWEEP_DIR/sweep.csv and each run's summary.json
"""
import ast
import csv
import json
import pathlib
import re
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from plots.rundata import Run, restored_energy, served_demand, houses_restored_per_step, h_to_clock  # noqa: E402
from plots.sweep_figures import COLUMNS, render_sweep  # noqa: E402


def variant(base, out, pen, controller, seed):
    base = pathlib.Path(base).resolve()
    text = base.read_text()

    def setkey(key, value, text):
        pat = re.compile(rf"^{key}:[^\n#]*", re.M)
        if not pat.search(text):
            raise SystemExit(f"sweep_collect.py: {base}: top-level '{key}:' not found")
        return pat.sub(f"{key}: {value}   ", text, count=1)

    def abspath(key, text):
        m = re.search(rf"^{key}:\s*([^\s#]+)", text, re.M)
        if not m:
            return text
        p = pathlib.Path(m.group(1).strip("\"'"))
        if not p.is_absolute():
            p = (base.parent / p).resolve()
        return setkey(key, f'"{p}"', text)

    text = setkey("gei_penetration_pct", pen, text)
    text = setkey("controller", controller, text)
    text = setkey("seed", seed, text)
    text = abspath("feeder", text)
    text = abspath("profiles_dir", text)
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(f"# sweep variant of {base}: penetration {pen} %, controller {controller}, seed {seed}\n" + text)


def first_line(path):
    try:
        for line in pathlib.Path(path).read_text().splitlines():
            if "error" in line.lower():
                return line.strip()[:200]
    except OSError:
        pass
    return ""


def row(sweep_csv, run_dir, pen, controller, seed, rc):
    run_dir = pathlib.Path(run_dir)
    r = {c: "" for c in COLUMNS}
    r.update(penetration=pen, controller=controller, seed=seed, run_dir=str(run_dir))
    run = Run(run_dir)
    s = run.summary
    if int(rc) != 0 or s is None:
        why = first_line(run_dir / "logs" / "utility.out") or first_line(run_dir / "logs" / "grid_sim.out")
        r["status"] = f"failed rc={rc}" + (f": {why}" if why else "")
    else:
        r["status"] = "ok"
        e = restored_energy(run) or {}
        r["restored_load_kwh"] = s.get("restored_load_kwh", round(e.get("total", float("nan")), 4))
        r["restored_load_kwh_before_tg"] = round(e["before_tg"], 4) if e else ""
        r["net_served_kwh_before_tg"] = round(e["net_before_tg"], 4) if e else ""
        dem = served_demand(run)
        if dem:
            r["served_demand_kwh"] = round(dem["total"], 4)
            r["served_demand_kwh_before_tg"] = round(dem["before_tg"], 4)
        r["houses_restored"] = " ".join(map(str, houses_restored_per_step(run)))
        r["start"] = (run.scenario or {}).get("start", "")
        r["dt_s"] = run.dt_s
        r["tg_returns_at"] = h_to_clock(run.tg_return_h()) or ""
        be = s.get("block_energized_at") or {}
        feeder = [b for b in be if b.startswith("B")]
        r["all_blocks_energized_at"] = max(be[b] for b in feeder) if feeder and all(be[b] for b in feeder) else ""
        r["limit_violations"] = s.get("limit_violations", "")
        r["refused_commands"] = s.get("refused_commands", "")
        mpc = s.get("mpc") or {}
        r["mpc_time_s"] = mpc.get("median_s", "")
        r["mpc_max_s"] = mpc.get("max_s", "")
        r["mpc_repairs"] = mpc.get("repairs", "")
        r["mpc_fallbacks"] = mpc.get("fallbacks", "")
        r["min_frequency_hz"] = s.get("min_frequency_hz", "")
        r["max_rocof_hz_per_s"] = s.get("max_rocof_hz_per_s", "")
        r["wall_s"] = s.get("wall_s", "")
    path = pathlib.Path(sweep_csv)
    new = not path.exists()
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        if new:
            w.writeheader()
        w.writerow(r)
    print(json.dumps({k: r[k] for k in ("penetration", "controller", "seed", "status", "restored_load_kwh",
                                        "restored_load_kwh_before_tg", "all_blocks_energized_at")}))


def print_table(sweep_csv):
    """Energy before the TG per penetration and controller (mean over seeds), and the two
    things the issue asks the sweep to show: rising with penetration, MPC not below greedy."""
    if not sweep_csv.exists():
        return
    with open(sweep_csv, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    for col, what in (("restored_load_kwh_before_tg", "restored load (grid energy to served houses)"),
                      ("served_demand_kwh_before_tg", "demand of served houses (house logs)")):
        by = {}
        for r in rows:
            if r.get(col) not in (None, ""):
                by.setdefault((r["controller"], float(r["penetration"])), []).append(float(r[col]))
        if not by:
            continue
        mean = {k: sum(v) / len(v) for k, v in by.items()}
        pens = sorted({p for _, p in mean})
        ctls = sorted({c for c, _ in mean})
        print(f"{what} before the TG returns, kWh (mean over seeds):")
        print("  penetration " + " ".join(f"{c:>10}" for c in ctls))
        for p in pens:
            print(f"  {p:>10g} % " + " ".join(f"{mean[(c, p)]:>10.2f}" if (c, p) in mean else f"{'failed':>10}"
                                            for c in ctls))
        for c in ctls:
            ys = [mean[(c, p)] for p in pens if (c, p) in mean]
            if len(ys) > 1:
                rising = all(b >= a - 1e-9 for a, b in zip(ys, ys[1:]))
                print(f"  {c}: {'rises' if rising else 'does NOT rise'} with penetration")
        if "mpc" in ctls and "greedy" in ctls:
            below = [p for p in pens if (("mpc", p) in mean and ("greedy", p) in mean
                                         and mean[("mpc", p)] < mean[("greedy", p)] - 1e-9)]
            print("  mpc " + (f"below greedy at {', '.join(f'{p:g} %' for p in below)}" if below
                              else "not below greedy at any penetration with both"))

def markdown_table(sweep_dir, controller="mpc"):
    """Per penetration over the seeds: energy, violations, repairs, frequency, the stated
    mismatch's record, the MPC's time per step and the wall time (docs/experiments.md)."""
    sweep_dir = pathlib.Path(sweep_dir)
    with open(sweep_dir / "sweep.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["controller"] == controller]
    print("| GEI | runs ok | kWh delivered before the TG | kWh over the run | violations / refused commands | "
          "repairs / fallbacks | lowest f (Hz) / largest RoCoF (Hz/s) | island steps beyond the stated mismatch / "
          "largest share of it | MPC s a step: median (range over seeds) / max | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    span = lambda xs, fmt: f"{fmt.format(min(xs))}-{fmt.format(max(xs))}" if xs else "-"  # noqa: E731
    for pen in sorted({float(r["penetration"]) for r in rows}):
        at = [r for r in rows if float(r["penetration"]) == pen]
        ok = [r for r in at if r["status"] == "ok"]
        num = lambda col: [float(r[col]) for r in ok if r.get(col) not in (None, "")]  # noqa: E731
        viol = sum(ast.literal_eval(r["limit_violations"]).get("total", 0) for r in ok if r["limit_violations"])
        beyond = steps = 0
        share = 0.0
        for r in ok:
            sm = json.loads((sweep_dir / r["run_dir"] / "summary.json").read_text()).get("step_mismatch") or {}
            beyond += sm.get("beyond_stated", 0)
            steps += sm.get("island_steps", 0)
            share = max(share, sm.get("largest_of_stated", 0.0))
        print(f"| {pen:g} % | {len(ok)} of {len(at)} | {span(num('restored_load_kwh_before_tg'), '{:.0f}')} | "
              f"{span(num('restored_load_kwh'), '{:.0f}')} | {viol} / {sum(num('refused_commands')):.0f} | "
              f"{sum(num('mpc_repairs')):.0f} / {sum(num('mpc_fallbacks')):.0f} | "
              f"{min(num('min_frequency_hz'), default=float('nan')):.2f} / "
              f"{max(num('max_rocof_hz_per_s'), default=float('nan')):.2f} | {beyond} of {steps} / {share:.2f} | "
              f"{span(num('mpc_time_s'), '{:.1f}')} / {max(num('mpc_max_s'), default=float('nan')):.1f} | "
              f"{span(num('wall_s'), '{:.0f}')} |")


def main(argv):
    if len(argv) >= 2 and argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    option = next((a for a in argv[1:] if a.startswith("-")), None)
    if option is not None:
        print(f"sweep_collect.py: unknown option '{option}'\n{__doc__.strip()}", file=sys.stderr)
        return 2
    if len(argv) >= 2 and argv[1] == "variant" and len(argv) == 7:
        variant(*argv[2:])
    elif len(argv) >= 2 and argv[1] == "row" and len(argv) == 8:
        row(*argv[2:])
    elif len(argv) in (3, 4) and argv[1] == "table":
        markdown_table(*argv[2:])
    elif len(argv) == 3 and argv[1] == "figures":
        print_table(pathlib.Path(argv[2]) / "sweep.csv")
        for f in render_sweep(argv[2]):
            print(f"  {f.name}: {f.path if f.path else 'skipped'}{' (' + f.note + ')' if f.note else ''}")
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
