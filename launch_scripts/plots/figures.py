"""One function per figure of a run. Each takes (run, out_dir) and returns a Figure: the PNG
path (None when the figure could not be drawn), a note saying what was missing, and the
data it plotted (so that tests can check the values drawn against the CSVs and ranges).
"""
import dataclasses
import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter, MultipleLocator  # noqa: E402
import numpy as np  # noqa: E402

from .rundata import clock_to_h, h_to_clock, fnum, read_buscoords, read_dss_edges  # noqa: E402

FLEX_HOUSES = (38, 99)       # the paper's flexibility-range figure
FLEX_AT = "09:45"            # ... at this step
TRACK_HOUSES = (38, 50, 59, 99)  # the paper's four GEI schedules
INSIDE_HOUSE = 38            # the paper's house inside story
DPI = 110


@dataclasses.dataclass
class Figure:
    name: str
    title: str
    path: pathlib.Path = None
    note: str = ""
    data: dict = dataclasses.field(default_factory=dict)


def clock_axis(ax, span_h=None):
    """HH:MM ticks: every 15 min up to 2 h, every 30 min up to 5 h, hourly beyond."""
    ax.xaxis.set_major_formatter(FuncFormatter(lambda h, _: h_to_clock(h)))
    step = 0.25 if span_h is None or span_h <= 2 else 0.5 if span_h <= 5 else 1.0
    ax.xaxis.set_major_locator(MultipleLocator(step))
    ax.set_xlabel("time of day")


def save(fig, out_dir, f):
    out_dir.mkdir(parents=True, exist_ok=True)
    f.path = out_dir / f"{f.name}.png"
    fig.savefig(f.path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return f


def skipped(f, why):
    f.note = why
    return f


def step_plot(ax, t, y, **kw):
    """Step-wise series: value y[i] holds over [t[i], t[i] + dt]."""
    return ax.step(t, y, where="post", **kw)


def extend(t, y, dt_h):
    """Appends the end of the last interval so that step plots show it."""
    if len(t) == 0:
        return t, y
    return list(t) + [t[-1] + dt_h], list(y) + [y[-1]]


# ---------------------------------------------------------------------------------------
def fig_cranking_path(run, out_dir):
    f = Figure("cranking_path", "Cranking-path sequence on the feeder map")
    coords_path = run.buscoords_path()
    feeder = run.feeder_path()
    blocks = run.blocks()
    if coords_path is None or feeder is None or not feeder.exists():
        return skipped(f, "feeder file or bus coordinates not found (scenario file missing?)")
    if not blocks:
        return skipped(f, "scenario has no block list")
    coords = read_buscoords(coords_path)
    edges = read_dss_edges(feeder)
    energized = run.block_energized_h()
    if not energized:
        return skipped(f, "no block energization times (summary.json and blocks.csv missing)")
    bus_block = run.bus_block()
    times = sorted({t for t in energized.values() if t is not None})
    cmap = plt.get_cmap("viridis", max(len(times), 1))
    color_of_time = {t: cmap(i) for i, t in enumerate(times)}

    def bus_color(bus):
        b = bus_block.get(bus)
        t = energized.get(b) if b else None
        return color_of_time[t] if t is not None else (0.75, 0.75, 0.75, 1.0)

    fig, ax = plt.subplots(figsize=(9, 9))
    drawn = 0
    for a, b, kind in edges:
        if a not in coords or b not in coords:
            continue
        (x1, y1), (x2, y2) = coords[a], coords[b]
        same = bus_block.get(a) == bus_block.get(b)
        col = bus_color(a) if same else (0.6, 0.6, 0.6, 1.0)
        ax.plot([x1, x2], [y1, y2], color=col, lw=3 if same else 1, ls="-" if kind != "transformer" else ":",
                zorder=1)
        drawn += 1
    xs = [coords[b][0] for b in bus_block if b in coords]
    ys = [coords[b][1] for b in bus_block if b in coords]
    ax.scatter(xs, ys, s=10, c=[bus_color(b) for b in bus_block if b in coords], zorder=2)
    # Block labels at the centroid of their buses.
    for name, buses in blocks.items():
        pts = [coords[b.lower()] for b in buses if b.lower() in coords]
        if not pts:
            continue
        cx, cy = np.mean([p[0] for p in pts]), np.mean([p[1] for p in pts])
        t = energized.get(name)
        if len(pts) == 1:  # a source's own bus (GFM, TG): a small label beside it
            ax.annotate(f"{name} {h_to_clock(t) if t is not None else 'never'}", (cx, cy), xytext=(-10, -16),
                        textcoords="offset points", fontsize=7, color="dimgray", zorder=5)
            ax.scatter([cx], [cy], marker="*", s=160, color=bus_color(buses[0].lower()), edgecolor="black", zorder=6)
            continue
        ax.annotate(f"{name}\n{h_to_clock(t) if t is not None else 'never'}", (cx, cy), fontsize=8,
                    ha="center", va="center", weight="bold",
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec=bus_color(buses[0].lower()), alpha=0.85),
                    zorder=5)
    closed = run.switch_closed_h()
    for name, (a, b, typ) in run.switches().items():
        a, b = a.lower(), b.lower()
        if a not in coords or b not in coords:
            continue
        x, y = (coords[a][0] + coords[b][0]) / 2, (coords[a][1] + coords[b][1]) / 2
        t = closed.get(name)
        marker = "D" if typ == "SSW" else "s"
        ax.scatter([x], [y], marker=marker, s=80, facecolor="black" if t is not None else "white",
                   edgecolor="red" if typ == "SSW" else "black", linewidth=1.5, zorder=6)
        ax.annotate(f"{name} {h_to_clock(t) if t is not None else 'open'}", (x, y), xytext=(6, 6),
                    textcoords="offset points", fontsize=7, color="darkred" if typ == "SSW" else "black", zorder=7)
    handles = [plt.Line2D([], [], color=color_of_time[t], lw=4, label=f"energized {h_to_clock(t)}") for t in times]
    handles.append(plt.Line2D([], [], color=(0.75, 0.75, 0.75), lw=4, label="never energized"))
    handles.append(plt.Line2D([], [], marker="s", ls="", mfc="black", mec="black", label="ESW (filled: closed)"))
    handles.append(plt.Line2D([], [], marker="D", ls="", mfc="black", mec="red", label="SSW (filled: closed)"))
    handles.append(plt.Line2D([], [], marker="*", ls="", mfc="white", mec="black", ms=12, label="source (GFM, TG)"))
    ax.legend(handles=handles, loc="upper left", fontsize=8)
    ax.set_xlabel("x (feeder coordinates, ft)")
    ax.set_ylabel("y (feeder coordinates, ft)")
    ax.set_title("Cranking paths: blocks coloured by energization time (start of the step)")
    ax.set_aspect("equal", adjustable="datalim")
    f.data = {"edges_drawn": drawn, "energized_h": {k: v for k, v in energized.items()}}
    return save(fig, out_dir, f)


def fig_load_per_block(run, out_dir):
    f = Figure("load_per_block", "Load served per bus block")
    rows = run.table("houses.csv")
    if not rows:
        return skipped(f, "houses.csv missing or empty")
    hb = run.house_bus()
    bb = run.bus_block()
    if not bb:
        return skipped(f, "scenario file with blocks not found")
    times = sorted({clock_to_h(r["time"]) for r in rows})
    idx = {t: i for i, t in enumerate(times)}
    blocks = sorted({bb.get(hb.get(int(r["house"]), "").lower(), "?") for r in rows},
                    key=lambda b: (len(b), b))
    p = {b: np.zeros(len(times)) for b in blocks}
    n = {b: np.zeros(len(times)) for b in blocks}
    for r in rows:
        if r["served"] != "1":
            continue
        b = bb.get(hb.get(int(r["house"]), "").lower(), "?")
        i = idx[clock_to_h(r["time"])]
        p[b][i] += fnum(r["meter_kw"], 0.0)
        n[b][i] += 1
    # Demand (load + HVAC) of the served houses, from the houses' own logs when the run has
    # them: closer to the paper's restored demand P^D than the net meter reading.
    demand = {b: np.zeros(len(times)) for b in blocks}
    logs = 0
    for h in sorted({int(r["house"]) for r in rows}):
        log = run.table(f"houses/house_{h}/log.csv")
        if not log:
            continue
        logs += 1
        b = bb.get(hb.get(h, "").lower(), "?")
        for r in log:
            t = clock_to_h(r["time"])
            if r.get("served") == "1" and t in idx:
                demand[b][idx[t]] += fnum(r.get("load_kw"), 0.0) + fnum(r.get("hvac_kw"), 0.0)
    panels = 3 if logs else 2
    fig, axes = plt.subplots(panels, 1, figsize=(10, 3.2 * panels + 1), sharex=True,
                             gridspec_kw={"height_ratios": [2] * (panels - 1) + [1]})
    a1, a2 = axes[0], axes[-1]
    cmap = plt.get_cmap("tab20")
    for j, b in enumerate(blocks):
        t, y = extend(times, p[b], run.dt_h)
        step_plot(a1, t, y, color=cmap(j % 20), label=b, lw=1.8)
        t, y = extend(times, n[b], run.dt_h)
        step_plot(a2, t, y, color=cmap(j % 20), lw=1.8)
        if logs:
            t, y = extend(times, demand[b], run.dt_h)
            step_plot(axes[1], t, y, color=cmap(j % 20), lw=1.8)
    if logs:
        axes[1].set_ylabel("served houses' demand\nload + HVAC (kW)")
        axes[1].set_title(f"Demand restored per block (houses' own logs, {logs} of {len(hb)} houses)", fontsize=10)
    a1.axhline(0, color="black", lw=0.6)
    a1.set_ylabel("served houses' net meter power (kW)\n(negative: houses export)")
    a1.legend(ncol=6, fontsize=8, loc="best")
    a1.set_title("Load served per bus block (houses' meter readings while energized)")
    a2.set_ylabel("houses served")
    tg = run.tg_return_h()
    for ax in axes:
        if tg is not None and times and tg <= times[-1] + run.dt_h:
            ax.axvline(tg, color="red", ls="--", lw=1, label="TG returns")
        ax.grid(alpha=0.3)
    clock_axis(a2, times[-1] - times[0] if times else None)
    f.data = {"p_kw": {b: p[b].tolist() for b in blocks}, "served": {b: n[b].tolist() for b in blocks},
              "demand_kw": {b: demand[b].tolist() for b in blocks} if logs else None}
    if not logs:
        f.note = "no house logs (houses/house_<id>/log.csv): demand panel left out"
    return save(fig, out_dir, f)


def fig_gfm_frequency(run, out_dir):
    f = Figure("gfm_frequency", "GFM frequencies, RoCoF and nadir against their limits")
    rows = run.table("gfm.csv")
    if not rows:
        return skipped(f, "gfm.csv missing or empty")
    lim = run.limits()
    fmin, fmax = lim.get("frequency_min_hz"), lim.get("frequency_max_hz")
    rocof_lim = lim.get("rocof_hz_per_s")
    nad_dev = lim.get("nadir_max_deviation_hz")
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    gfms = sorted({r["gfm"] for r in rows})
    data = {}
    for g in gfms:
        rs = [r for r in rows if r["gfm"] == g]
        t = [clock_to_h(r["time"]) for r in rs]
        fz = [fnum(r["f_hz"]) for r in rs]
        rc = [fnum(r.get("rocof_hz_s")) for r in rs]
        nd = [fnum(r.get("nadir_hz")) for r in rs]
        axes[0].plot(t, fz, marker="o", label=f"{g} f (end of step)")
        axes[1].plot(t, np.abs(rc), marker="o", label=f"{g} |RoCoF|")
        axes[2].plot(t, nd, marker="o", label=f"{g} nadir")
        data[g] = {"f_hz": fz, "rocof_hz_s": rc, "nadir_hz": nd}
    if fmin is not None:
        axes[0].axhline(fmin, color="red", ls="--", label=f"limits {fmin}-{fmax} Hz")
    if fmax is not None:
        axes[0].axhline(fmax, color="red", ls="--")
    axes[0].axhline(60.0, color="gray", lw=0.6)
    if rocof_lim is not None:
        axes[1].axhline(rocof_lim, color="red", ls="--", label=f"RoCoF limit {rocof_lim} Hz/s")
    if nad_dev is not None:
        axes[2].axhline(60.0 - nad_dev, color="red", ls="--", label=f"nadir limits 60 ± {nad_dev:g} Hz")
        axes[2].axhline(60.0 + nad_dev, color="red", ls="--")
    axes[0].set_ylabel("frequency (Hz)")
    axes[1].set_ylabel("|RoCoF| (Hz/s)")
    axes[2].set_ylabel("frequency nadir (Hz)")
    axes[0].set_title("GFM frequencies (VSG) per step")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    ts = sorted({clock_to_h(r["time"]) for r in rows})
    clock_axis(axes[2], ts[-1] - ts[0])
    f.data = data
    return save(fig, out_dir, f)


def fig_gfm_power(run, out_dir):
    f = Figure("gfm_power", "GFM active and reactive power against their rating, and state of charge")
    rows = run.table("gfm.csv")
    if not rows:
        return skipped(f, "gfm.csv missing or empty")
    rated = {g["name"]: g for g in (run.scenario or {}).get("gfms") or []}
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    data = {}
    for j, g in enumerate(sorted({r["gfm"] for r in rows})):
        rs = [r for r in rows if r["gfm"] == g]
        t = [clock_to_h(r["time"]) for r in rs]
        c = plt.get_cmap("tab10")(j % 10)
        p, q, soc = [fnum(r["p_kw"]) for r in rs], [fnum(r["q_kvar"]) for r in rs], [fnum(r["soc"]) for r in rs]
        a1.plot(t, p, marker="o", color=c, label=f"{g} P (kW, + discharging)")
        a1.plot(t, q, marker="x", ls=":", color=c, label=f"{g} Q (kvar)")
        a2.plot(t, np.array(soc) * 100, marker="o", color=c, label=f"{g} state of charge")
        if g in rated and rated[g].get("s_rated_kva"):
            s_r = float(rated[g]["s_rated_kva"])
            a1.axhline(s_r, color=c, ls="--", lw=0.8, label=f"{g} rating ±{s_r:g} kVA")
            a1.axhline(-s_r, color=c, ls="--", lw=0.8)
        if g in rated and rated[g].get("soc_min") is not None:
            a2.axhline(100 * float(rated[g]["soc_min"]), color=c, ls="--", lw=0.8, label=f"{g} minimum SoC")
        data[g] = {"p_kw": p, "q_kvar": q, "soc": soc}
    a2.axhline(100, color="gray", lw=0.6)
    a1.axhline(0, color="black", lw=0.5)
    a1.set_ylabel("power (kW, kvar)")
    a2.set_ylabel("state of charge (%)")
    a1.set_title("Grid-forming BESS output per step")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=2)
    ts = sorted({clock_to_h(r["time"]) for r in rows})
    clock_axis(a2, ts[-1] - ts[0])
    f.data = data
    return save(fig, out_dir, f)


def fig_voltages(run, out_dir):
    f = Figure("voltages", "Node voltages per block against 0.95/1.05 pu")
    rows = run.table("voltages.csv")
    if not rows:
        return skipped(f, "voltages.csv missing or empty (no AC power-flow results in this run)")
    bb = run.bus_block()
    lim = run.limits()
    vmin, vmax = lim.get("voltage_min_pu", 0.95), lim.get("voltage_max_pu", 1.05)
    times = sorted({clock_to_h(r["time"]) for r in rows})
    idx = {t: i for i, t in enumerate(times)}
    per = {}
    for r in rows:
        v = fnum(r["v_pu"])
        if not math.isfinite(v) or v <= 0.0:
            continue  # de-energized node
        b = bb.get(r["bus"].lower(), "other")
        lo_hi = per.setdefault(b, (np.full(len(times), np.nan), np.full(len(times), np.nan)))
        i = idx[clock_to_h(r["time"])]
        lo_hi[0][i] = v if np.isnan(lo_hi[0][i]) else min(lo_hi[0][i], v)
        lo_hi[1][i] = v if np.isnan(lo_hi[1][i]) else max(lo_hi[1][i], v)
    if not per:
        return skipped(f, "voltages.csv has no energized node")
    fig, ax = plt.subplots(figsize=(10, 6))
    cmap = plt.get_cmap("tab20")
    for j, b in enumerate(sorted(per, key=lambda b: (len(b), b))):
        lo, hi = per[b]
        ax.fill_between(times, lo, hi, color=cmap(j % 20), alpha=0.25, step="post")
        ax.plot(times, lo, color=cmap(j % 20), lw=1.2, drawstyle="steps-post", label=f"{b} min/max")
        ax.plot(times, hi, color=cmap(j % 20), lw=1.2, drawstyle="steps-post")
    ax.axhline(vmin, color="red", ls="--", label=f"{vmin} / {vmax} pu")
    ax.axhline(vmax, color="red", ls="--")
    ax.set_ylabel("node voltage magnitude (pu)")
    ax.set_title("Node voltages per bus block (energized nodes, all phases)")
    ax.legend(ncol=4, fontsize=8)
    ax.grid(alpha=0.3)
    clock_axis(ax, times[-1] - times[0])
    f.data = {"v_min": {b: np.nanmin(per[b][0]) for b in per}, "v_max": {b: np.nanmax(per[b][1]) for b in per}}
    return save(fig, out_dir, f)


def _horizon_rows(run, table, at_h):
    rows = run.table(table)
    if not rows:
        return None, None
    times = sorted({clock_to_h(r["time"]) for r in rows})
    if at_h not in times:
        at_h = min(times, key=lambda t: abs(t - at_h))
    return [r for r in rows if clock_to_h(r["time"]) == at_h], at_h


def fig_flex_ranges(run, out_dir, houses=FLEX_HOUSES, at=FLEX_AT):
    f = Figure("flex_ranges", f"Flexibility ranges of houses {', '.join(map(str, houses))} sent at {at}")
    rows, at_h = _horizon_rows(run, "FlexibilityRange.csv", clock_to_h(at))
    if rows is None:
        return skipped(f, "FlexibilityRange.csv missing or empty")
    present = [h for h in houses if any(int(r["house_id"]) == h for r in rows)]
    if not present:
        return skipped(f, f"no range from houses {houses} at {h_to_clock(at_h)}")
    notes = []
    if h_to_clock(at_h) != at:
        notes.append(f"no step at {at} in this run; shown at {h_to_clock(at_h)}")
    missing = [h for h in houses if h not in present]
    if missing:
        notes.append(f"houses {missing} not in this run")
    fig, axes = plt.subplots(1, len(present), figsize=(6 * len(present), 4.5), squeeze=False)
    data = {}
    for ax, h in zip(axes[0], present):
        rs = sorted((r for r in rows if int(r["house_id"]) == h), key=lambda r: int(r["interval"]))
        t = [at_h + (int(r["interval"]) - 1) * run.dt_h for r in rs]
        lo = [fnum(r["lower_kw"]) for r in rs]
        hi = [fnum(r["upper_kw"]) for r in rs]
        te, loe = extend(t, lo, run.dt_h)
        _, hie = extend(t, hi, run.dt_h)
        ax.fill_between(te, loe, hie, step="post", color="tab:blue", alpha=0.3, label="flexibility range")
        step_plot(ax, te, loe, color="tab:blue", lw=1.5, label="lower bound")
        step_plot(ax, te, hie, color="tab:orange", lw=1.5, label="upper bound")
        ax.axhline(0, color="black", lw=0.6)
        ax.set_ylabel("net power at the meter (kW)")
        ax.set_title(f"GEI {h}: range sent at {h_to_clock(at_h)} for the next {len(rs)} steps")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        clock_axis(ax, te[-1] - te[0])
        data[h] = {"lower_kw": lo, "upper_kw": hi}
    f.data = data
    f.note = "; ".join(notes)
    return save(fig, out_dir, f)


def fig_dispatch(run, out_dir, houses=FLEX_HOUSES, at=FLEX_AT):
    f = Figure("dispatch", f"Dispatch signals sent back to houses {', '.join(map(str, houses))} at {at}")
    rows, at_h = _horizon_rows(run, "DispatchSignal.csv", clock_to_h(at))
    if rows is None:
        return skipped(f, "DispatchSignal.csv missing or empty")
    ranges, _ = _horizon_rows(run, "FlexibilityRange.csv", at_h)
    present = [h for h in houses if any(int(r["house_id"]) == h for r in rows)]
    if not present:
        return skipped(f, f"no dispatch to houses {houses} at {h_to_clock(at_h)}")
    fig, axes = plt.subplots(1, len(present), figsize=(6 * len(present), 4.5), squeeze=False)
    data = {}
    for ax, h in zip(axes[0], present):
        rs = sorted((r for r in rows if int(r["house_id"]) == h), key=lambda r: int(r["interval"]))
        t = [at_h + (int(r["interval"]) - 1) * run.dt_h for r in rs]
        p = [fnum(r["p_ref_kw"]) for r in rs]
        served = rs[0]["served"] == "1" if rs else False
        rng = None
        if ranges:
            rr = sorted((r for r in ranges if int(r["house_id"]) == h), key=lambda r: int(r["interval"]))
            if rr:
                tr = [at_h + (int(r["interval"]) - 1) * run.dt_h for r in rr]
                te, lo = extend(tr, [fnum(r["lower_kw"]) for r in rr], run.dt_h)
                _, hi = extend(tr, [fnum(r["upper_kw"]) for r in rr], run.dt_h)
                rng = (lo[:-1], hi[:-1])
                ax.fill_between(te, lo, hi, step="post", color="tab:blue", alpha=0.2, label="flexibility range")
        te, pe = extend(t, p, run.dt_h)
        step_plot(ax, te, pe, color="red", lw=2, label="dispatch signal p_ref")
        ax.axhline(0, color="black", lw=0.6)
        ax.set_ylabel("net power at the meter (kW)")
        ax.set_title(f"GEI {h}: dispatch at {h_to_clock(at_h)} ({'served' if served else 'not served: all zero'})")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        clock_axis(ax, te[-1] - te[0])
        data[h] = {"p_ref_kw": p, "served": served, "at": h_to_clock(at_h), "range_kw": rng}
    f.data = data
    if h_to_clock(at_h) != at:
        f.note = f"no step at {at} in this run; shown at {h_to_clock(at_h)}"
    return save(fig, out_dir, f)


def fig_house_tracking(run, out_dir, houses=TRACK_HOUSES):
    f = Figure("house_tracking", f"Range, dispatch and actual power of houses {', '.join(map(str, houses))}")
    rows = run.table("houses.csv")
    if not rows:
        return skipped(f, "houses.csv missing or empty")
    present = [h for h in houses if any(int(r["house"]) == h for r in rows)]
    if not present:
        return skipped(f, f"houses {houses} not in this run")
    fig, axes = plt.subplots(len(present), 1, figsize=(10, 2.8 * len(present)), sharex=True, squeeze=False)
    data = {}
    for ax, h in zip(axes[:, 0], present):
        rs = [r for r in rows if int(r["house"]) == h]
        t = [clock_to_h(r["time"]) for r in rs]
        lo = [fnum(r["lower_kw"]) for r in rs]
        hi = [fnum(r["upper_kw"]) for r in rs]
        disp = [fnum(r["dispatch_kw"]) for r in rs]
        meter = [fnum(r["meter_kw"]) for r in rs]
        served = [r["served"] == "1" for r in rs]
        te, loe = extend(t, lo, run.dt_h)
        _, hie = extend(t, hi, run.dt_h)
        ax.fill_between(te, loe, hie, step="post", color="tab:blue", alpha=0.25, label="flexibility range (next step)")
        _, de = extend(t, disp, run.dt_h)
        step_plot(ax, te, de, color="red", lw=2, label="dispatch")
        _, me = extend(t, meter, run.dt_h)
        step_plot(ax, te, me, color="black", lw=1.2, ls="--", label="actual (meter)")
        for ti, s in zip(t, served):
            if not s:
                ax.axvspan(ti, ti + run.dt_h, color="gray", alpha=0.15, lw=0)
        gei = rs[0].get("gei") == "1"
        ax.set_ylabel("kW")
        ax.set_title(f"house {h} ({'GEI' if gei else 'no GEI'}); grey: not served", fontsize=10)
        ax.axhline(0, color="black", lw=0.5)
        ax.grid(alpha=0.3)
        data[h] = {"lower_kw": lo, "upper_kw": hi, "dispatch_kw": disp, "meter_kw": meter, "served": served}
    axes[0, 0].legend(fontsize=8, ncol=3, loc="upper right")
    ts = sorted({clock_to_h(r["time"]) for r in rows})
    clock_axis(axes[-1, 0], ts[-1] - ts[0] + run.dt_h)
    f.data = data
    missing = [h for h in houses if h not in present]
    if missing:
        f.note = f"houses {missing} not in this run"
    return save(fig, out_dir, f)


def house_comfort_band(run, house_id):
    """(min, max, source) indoor comfort band of a house. The house log does not carry it;
    the house's parameters are drawn again from the scenario seed with the agent's own
    tool (gei_agent flex --draw-id ... --save-house), which is what the run's agent does.
    Without the tool or the scenario: the HouseParams defaults 22.0-25.5 C."""
    import json
    import subprocess
    import tempfile
    from .rundata import ROOT
    exe = ROOT / "build/bin/gei_agent"
    sc = run.scenario or {}
    if exe.exists() and "seed" in sc:
        data = pathlib.Path(sc.get("profiles_dir", ROOT / "data"))
        if not data.is_absolute() and run.scenario_path:
            data = (run.scenario_path.parent / data).resolve()
        with tempfile.TemporaryDirectory() as d:
            cmd = [str(exe), "flex", "--draw-id", str(house_id), "--seed", str(sc["seed"]), "--at",
                   str(sc.get("start", "09:00")), "--out", f"{d}/flex.json", "--save-house", f"{d}/house.json",
                   "--data", str(data)]
            try:
                subprocess.run(cmd, capture_output=True, timeout=60, check=True)
                p = json.loads(pathlib.Path(d, "house.json").read_text())
                return p["comfort_min_c"], p["comfort_max_c"], "drawn again from the scenario seed"
            except (subprocess.SubprocessError, OSError, KeyError, ValueError):
                pass
    return 22.0, 25.5, "HouseParams defaults (house parameters could not be drawn again)"


def fig_house_inside(run, out_dir, house=INSIDE_HOUSE):
    f = Figure("house_inside", f"House {house} inside story: HVAC, battery, PV, load, indoor temperature")
    rows = run.table(f"houses/house_{house}/log.csv")
    if not rows:
        return skipped(f, f"houses/house_{house}/log.csv missing or empty (house's private log)")
    t = [clock_to_h(r["time"]) for r in rows]
    col = lambda k: [fnum(r.get(k)) for r in rows]  # noqa: E731
    hvac, pv, load, net = col("hvac_kw"), col("pv_kw"), col("load_kw"), col("net_kw")
    bat = [d - c for d, c in zip(col("battery_discharge_kw"), col("battery_charge_kw"))]
    energy = col("battery_energy_kwh")
    temp = col("room_temp_c")
    disp = col("dispatch_kw")
    served = [r.get("served") == "1" for r in rows]
    if "comfort_min_c" in rows[0] and "comfort_max_c" in rows[0]:
        cmin, cmax = fnum(rows[0]["comfort_min_c"]), fnum(rows[0]["comfort_max_c"])
        band_note = ""
    else:
        cmin, cmax, src = house_comfort_band(run, house)
        band_note = f"comfort band: {src}"
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(10, 10), sharex=True, gridspec_kw={"height_ratios": [2, 1, 1]})
    dt = run.dt_h
    for y, lab, c in ((hvac, "HVAC (kW)", "tab:blue"), (bat, "battery discharge (+) / charge (-) (kW)", "tab:green"),
                      (pv, "PV (kW)", "gold"), (load, "other load (kW)", "tab:purple"),
                      (net, "net at meter (kW)", "black")):
        te, ye = extend(t, y, dt)
        step_plot(a1, te, ye, label=lab, color=c, lw=1.8 if c != "black" else 1.2)
    if any(math.isfinite(d) for d in disp):
        te, de = extend(t, disp, dt)
        step_plot(a1, te, de, label="dispatch (kW)", color="red", ls="--", lw=1.5)
    for ti, s in zip(t, served):
        if not s:
            for ax in (a1, a2, a3):
                ax.axvspan(ti, ti + dt, color="gray", alpha=0.12, lw=0)
    a1.axhline(0, color="black", lw=0.5)
    a1.set_ylabel("power (kW)")
    a1.legend(fontsize=8, ncol=3, loc="lower center", bbox_to_anchor=(0.5, 1.08))
    a1.set_title(f"GEI {house}: operation over the run (grey: not served by the utility)")
    t_end = [x + dt for x in t]  # the log's states are at the end of each interval
    a2.plot(t_end, energy, marker="o", color="tab:green", label="battery energy (end of step)")
    a2.set_ylabel("battery energy (kWh)")
    a2.legend(fontsize=8)
    a3.plot(t_end, temp, marker="o", color="tab:red", label="indoor temperature (end of step)")
    a3.axhspan(cmin, cmax, color="tab:green", alpha=0.15, label=f"comfort band {cmin:.1f}-{cmax:.1f} °C")
    a3.set_ylabel("temperature (°C)")
    a3.legend(fontsize=8)
    for ax in (a1, a2, a3):
        ax.grid(alpha=0.3)
    clock_axis(a3, t[-1] - t[0] + dt)
    f.data = {"hvac_kw": hvac, "pv_kw": pv, "load_kw": load, "battery_kw": bat, "battery_energy_kwh": energy,
              "room_temp_c": temp, "comfort_c": (cmin, cmax)}
    f.note = band_note
    return save(fig, out_dir, f)


def _pick(cols, *words):
    for c in cols:
        lc = c.lower()
        if all(w in lc for w in words):
            return c
    return None


def fig_frequency_check(run, out_dir):
    """frequency_check.csv (grid_sim): step,time,gfm,island,tg_tied,dp_kw,sim_nadir_hz,
    pred_nadir_hz,sim_rocof_hz_s,pred_rocof_hz_s,sim_qss_hz,pred_qss_hz; the columns are
    found by name, so that a panel whose pair is absent is left out."""
    f = Figure("frequency_check", "Simulated versus predicted frequency nadir, RoCoF and QSS per step")
    rows = run.table("frequency_check.csv")
    if not rows:
        return skipped(f, "frequency_check.csv missing or empty (grid_sim without the frequency check)")
    cols = list(rows[0].keys())
    pairs = []
    for what, unit, ylabel in (("nadir", "Hz", "frequency nadir (Hz)"), ("rocof", "Hz/s", "|RoCoF| (Hz/s)"),
                               ("qss", "Hz", "quasi-steady-state frequency (Hz)")):
        cs, cp = _pick(cols, what, "sim"), _pick(cols, what, "pred")
        if cs and cp:
            pairs.append((what, cs, cp, ylabel))
    if not pairs or pairs[0][0] != "nadir":
        return skipped(f, f"frequency_check.csv has no simulated/predicted nadir columns (columns: {cols})")
    key = _pick(cols, "gfm") or _pick(cols, "island")
    groups = sorted({r[key] for r in rows}) if key else [None]
    fig, axes = plt.subplots(len(pairs), 1, figsize=(10, 3.6 * len(pairs)), sharex=True, squeeze=False)
    data = {}
    lim = run.limits()
    for j, g in enumerate(groups):
        rs = [r for r in rows if key is None or r[key] == g]
        t = [clock_to_h(r["time"]) for r in rs]
        c = plt.get_cmap("tab10")(j % 10)
        lab = f"{g} " if g else ""
        d = data.setdefault(g or "all", {})
        for ax, (what, cs, cp, _) in zip(axes[:, 0], pairs):
            ys, yp = [fnum(r[cs]) for r in rs], [fnum(r[cp]) for r in rs]
            d[f"{what}_sim"], d[f"{what}_pred"] = ys, yp
            if what == "rocof":
                ys, yp = np.abs(ys), np.abs(yp)
            ax.plot(t, ys, marker="o", color=c, label=f"{lab}simulated")
            ax.plot(t, yp, marker="x", ls="--", color=c, label=f"{lab}predicted (MPC's equations)")
    for ax, (what, _, _, ylabel) in zip(axes[:, 0], pairs):
        ax.set_ylabel(ylabel)
        if what == "nadir" and lim.get("nadir_max_deviation_hz") is not None:
            ax.axhline(60 - lim["nadir_max_deviation_hz"], color="red", ls="--", label="nadir limits (60 ± dev)")
            ax.axhline(60 + lim["nadir_max_deviation_hz"], color="red", ls="--")
        if what == "rocof" and lim.get("rocof_hz_per_s") is not None:
            ax.axhline(lim["rocof_hz_per_s"], color="red", ls="--", label="RoCoF limit")
        if what == "qss" and lim.get("qss_max_deviation_hz") is not None:
            ax.axhline(60 - lim["qss_max_deviation_hz"], color="red", ls="--", label="QSS limits (60 ± dev)")
            ax.axhline(60 + lim["qss_max_deviation_hz"], color="red", ls="--")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=2)
    axes[0, 0].set_title("Time-domain VSG simulation (grid_sim) versus the MPC's algebraic predictions")
    ts = sorted({clock_to_h(r["time"]) for r in rows})
    clock_axis(axes[-1, 0], ts[-1] - ts[0])
    f.data = data
    return save(fig, out_dir, f)


RUN_FIGURES = (fig_cranking_path, fig_load_per_block, fig_gfm_frequency, fig_gfm_power, fig_voltages, fig_flex_ranges,
               fig_dispatch, fig_house_tracking, fig_house_inside, fig_frequency_check)


def render_run(run, out_dir):
    """Every run figure; a figure that fails to render is reported, not raised."""
    out = []
    for fn in RUN_FIGURES:
        try:
            out.append(fn(run, out_dir))
        except Exception as e:  # a bad file must not cost the other figures
            plt.close("all")
            name = fn.__name__.removeprefix("fig_")
            out.append(Figure(name, name, note=f"failed: {type(e).__name__}: {e}"))
    return out
