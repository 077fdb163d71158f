"""Figures of a penetration sweep (DIR/sweep.csv written by launch_scripts/sweep.sh)."""
import csv
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures import Figure, save, clock_axis  # noqa: E402
from .rundata import clock_to_h, fnum  # noqa: E402

# sweep.csv columns, in order (sweep.sh writes them through sweep_collect.py)
COLUMNS = ["penetration", "controller", "seed", "status", "run_dir", "restored_load_kwh",
           "restored_load_kwh_before_tg", "net_served_kwh_before_tg", "served_demand_kwh", "served_demand_kwh_before_tg", "houses_restored", "start", "dt_s", "tg_returns_at",
           "all_blocks_energized_at", "limit_violations", "refused_commands", "mpc_time_s", "wall_s",
           "mpc_max_s", "mpc_repairs", "mpc_fallbacks", "min_frequency_hz", "max_rocof_hz_per_s"]


def read_sweep(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def ok_rows(rows):
    return [r for r in rows if r.get("status") == "ok"]


def _mean_by(rows, controller, key):
    """penetration -> mean of key over seeds, for one controller."""
    by = {}
    for r in rows:
        if r["controller"] != controller:
            continue
        v = fnum(r.get(key))
        if np.isfinite(v):
            by.setdefault(float(r["penetration"]), []).append(v)
    return {p: float(np.mean(v)) for p, v in sorted(by.items())}


def fig_sweep_restored(rows, out_dir):
    f = Figure("sweep_restored", "Restored load-hours and houses restored per step across penetrations")
    good = ok_rows(rows)
    if not good:
        return skipped_sweep(f, rows)
    controllers = sorted({r["controller"] for r in good})
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5))
    data = {}
    width = 0.8 / max(len(controllers), 1)
    pens = sorted({float(r["penetration"]) for r in good})
    x = np.arange(len(pens))
    for j, c in enumerate(controllers):
        tot = _mean_by(good, c, "restored_load_kwh")
        before = _mean_by(good, c, "restored_load_kwh_before_tg")
        a1.bar(x + (j - (len(controllers) - 1) / 2) * width, [tot.get(p, np.nan) for p in pens], width,
               label=f"{c}: whole run", alpha=0.45)
        a1.plot(x + (j - (len(controllers) - 1) / 2) * width, [before.get(p, np.nan) for p in pens], marker="o",
                ls="-", label=f"{c}: before the TG returns")
        demand = _mean_by(good, c, "served_demand_kwh_before_tg")
        if demand:
            a1.plot(x + (j - (len(controllers) - 1) / 2) * width, [demand.get(p, np.nan) for p in pens], marker="^",
                    ls=":", label=f"{c}: demand served before the TG (house logs)")
        data[c] = {"restored_kwh": tot, "restored_before_tg_kwh": before, "demand_before_tg_kwh": demand}
    a1.set_xticks(x, [f"{p:g} %" for p in pens])
    a1.set_xlabel("GEI penetration")
    a1.set_ylabel("restored load (kWh)")
    a1.axhline(0, color="black", lw=0.5)
    a1.set_title("Restored load-hours (mean over seeds)")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3, axis="y")
    # houses restored per step: one line per penetration (first controller, first seed of each)
    c0 = "mpc" if "mpc" in controllers else controllers[0]
    cmap = plt.get_cmap("viridis", max(len(pens), 2))
    span = 0
    for j, p in enumerate(pens):
        rs = [r for r in good if r["controller"] == c0 and float(r["penetration"]) == p]
        if not rs:
            continue
        counts = np.array([[int(v) for v in r["houses_restored"].split()] for r in rs
                           if len(r["houses_restored"].split()) == len(rs[0]["houses_restored"].split())], float)
        mean = counts.mean(axis=0)
        t0 = clock_to_h(rs[0]["start"])
        dt = fnum(rs[0]["dt_s"], 900.0) / 3600.0
        t = [t0 + k * dt for k in range(len(mean))]
        span = max(span, t[-1] - t[0])
        a2.step(t, mean, where="post", color=cmap(j), marker="o", label=f"{p:g} % GEI")
        data.setdefault("houses_restored", {})[p] = mean.tolist()
    tg = clock_to_h(good[0].get("tg_returns_at"))
    t_end = max((clock_to_h(r["start"]) + len(r["houses_restored"].split()) * fnum(r["dt_s"], 900.0) / 3600.0
                 for r in good), default=None)
    if tg is not None and t_end is not None and tg <= t_end:
        a2.axvline(tg, color="red", ls="--", label="TG returns")
    from matplotlib.ticker import MaxNLocator
    a2.yaxis.set_major_locator(MaxNLocator(integer=True))
    a2.set_ylabel("houses restored")
    a2.set_title(f"Houses restored per step ({c0})")
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    clock_axis(a2, span)
    f.data = data
    return save(fig, out_dir, f)


def skipped_sweep(f, rows):
    f.note = f"no successful run in sweep.csv ({len(rows)} rows, statuses: " \
             f"{sorted({r.get('status') for r in rows})})"
    return f


def fig_sweep_mpc_vs_greedy(rows, out_dir):
    f = Figure("sweep_mpc_vs_greedy", "MPC versus greedy baseline")
    good = ok_rows(rows)
    controllers = sorted({r["controller"] for r in good})
    if not good:
        return skipped_sweep(f, rows)
    if not ("mpc" in controllers and "greedy" in controllers):
        f.note = f"needs successful mpc and greedy runs; have {controllers or 'none'}" + \
                 (f" (failed: {sorted({r['controller'] for r in rows if r.get('status') != 'ok'})})"
                  if any(r.get("status") != "ok" for r in rows) else "")
        return f
    pens = sorted({float(r["penetration"]) for r in good})
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5))
    data = {}
    for c, m in (("mpc", "o"), ("greedy", "s")):
        before = _mean_by(good, c, "restored_load_kwh_before_tg")
        a1.plot(pens, [before.get(p, np.nan) for p in pens], marker=m, label=f"{c}: grid energy to served houses")
        demand = _mean_by(good, c, "served_demand_kwh_before_tg")
        if demand:
            a1.plot(pens, [demand.get(p, np.nan) for p in pens], marker=m, ls=":",
                    label=f"{c}: demand of served houses (house logs)")
        all_at = {}
        for r in good:
            if r["controller"] == c and clock_to_h(r["all_blocks_energized_at"]) is not None:
                all_at.setdefault(float(r["penetration"]), []).append(clock_to_h(r["all_blocks_energized_at"]))
        a2.plot(pens, [np.mean(all_at[p]) if p in all_at else np.nan for p in pens], marker=m, label=c)
        data[c] = {"before_tg_kwh": before, "all_blocks_h": {p: float(np.mean(v)) for p, v in all_at.items()}}
    a1.set_xlabel("GEI penetration (%)")
    a1.set_ylabel("restored load before the TG returns (kWh)")
    a1.set_title("Restored energy before the TG returns")
    a2.set_xlabel("GEI penetration (%)")
    a2.set_ylabel("all blocks energized at (time of day)")
    from matplotlib.ticker import FuncFormatter
    from .rundata import h_to_clock
    from matplotlib.ticker import MultipleLocator
    a2.yaxis.set_major_formatter(FuncFormatter(lambda h, _: h_to_clock(h)))
    a2.yaxis.set_major_locator(MultipleLocator(0.25))
    a2.set_title("When every block is energized (lower is better)")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
        ax.legend()
    f.data = data
    return save(fig, out_dir, f)


SWEEP_FIGURES = (fig_sweep_restored, fig_sweep_mpc_vs_greedy)


def render_sweep(sweep_dir, out_dir=None):
    sweep_dir = pathlib.Path(sweep_dir)
    out_dir = pathlib.Path(out_dir) if out_dir else sweep_dir / "figures"
    path = sweep_dir / "sweep.csv"
    if not path.exists():
        return [Figure(fn.__name__.removeprefix("fig_"), "", note=f"{path} not found") for fn in SWEEP_FIGURES]
    rows = read_sweep(path)
    out = []
    for fn in SWEEP_FIGURES:
        try:
            out.append(fn(rows, out_dir))
        except Exception as e:
            plt.close("all")
            out.append(Figure(fn.__name__.removeprefix("fig_"), "", note=f"failed: {type(e).__name__}: {e}"))
    return out
