#!/usr/bin/python3
"""Figures and a self-contained HTML report of a run folder.

    /usr/bin/python3 launch_scripts/make_report.py RUN_DIR [--sweep SWEEP_DIR] [--scenario FILE]

Writes RUN_DIR/figures/*.png and RUN_DIR/report.html (images embedded as base64): the
scenario parameters, the summary, the paper's reported outcomes beside this run's, and the
figures. A figure whose input is missing is skipped with a note. With --sweep, the sweep's
figures (from SWEEP_DIR/sweep.csv) are added. The scenario file is found as
RUN_DIR/scenario.yaml, else by the summary's scenario name under data/scenarios or
tests/data/scenarios, unless --scenario names it. Exit code 0 when the report was written.
"""
import argparse
import base64
import html
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from plots.rundata import Run, clock_to_h, h_to_clock, restored_energy, served_demand, houses_restored_per_step  # noqa: E402
from plots.figures import render_run  # noqa: E402
from plots.sweep_figures import render_sweep, read_sweep, ok_rows  # noqa: E402
from cli import parse_args  # noqa: E402

CSS = """
body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;font-size:13px;vertical-align:top}
th{background:#eee}figure{margin:2em 0}img{max-width:100%;border:1px solid #ddd}
.note{color:#a33;font-size:13px}.ok{color:#262}.diff{color:#a50}code{background:#f4f4f4}
"""


def esc(x):
    return html.escape(str(x))


def table(rows, header=None):
    out = ["<table>"]
    if header:
        out.append("<tr>" + "".join(f"<th>{esc(h)}</th>" for h in header) + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def fmt(v):
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (dict, list)):
        return f"<code>{esc(json.dumps(v))}</code>"
    return esc(v)


def first_served(run):
    rows = run.table("houses.csv") or []
    out = {}
    for r in rows:
        h = int(r["house"])
        if r["served"] == "1" and h not in out:
            out[h] = r["time"]
    return out


def scenario_section(run):
    sc = run.scenario
    if not sc:
        return "<p class='note'>scenario file not found: parameters not shown</p>"
    tg = sc.get("transmission_grid") or {}
    gei = sum(1 for _ in sc.get("houses") or [])
    rows = [("file", esc(run.scenario_path)), ("name", esc(sc.get("name"))), ("seed", esc(sc.get("seed"))),
            ("period", f"{esc(sc.get('start'))}–{esc(sc.get('end'))}, steps of {esc(sc.get('dt_s'))} s, "
                       f"horizon {esc(sc.get('horizon'))} steps"),
            ("GEI penetration", f"{esc(sc.get('gei_penetration_pct'))} % of {gei} houses"),
            ("controller (scenario)", esc(sc.get("controller"))),
            ("transmission grid", f"bus {esc(tg.get('bus'))}, {esc(tg.get('s_rated_kva'))} kVA, returns at "
                                  f"{esc(tg.get('returns_at'))}"),
            ("limits", fmt(sc.get("limits"))), ("synchronism", fmt(sc.get("synchronism")))]
    out = [table(rows, ["parameter", "value"])]
    gfms = sc.get("gfms") or []
    if gfms:
        keys = list(gfms[0].keys())
        out.append("<h3>Grid-forming BESS</h3>" + table([[fmt(g.get(k)) for k in keys] for g in gfms], keys))
    pvs = sc.get("pvs") or []
    if pvs:
        out.append("<h3>Grid-following PVs</h3>" +
                   table([[esc(p["name"]), esc(p["bus"]), fmt(p.get("p_rated_kw"))] for p in pvs],
                         ["name", "bus", "rated kW"]))
    return "\n".join(out)


def paper_table(run, sweep_rows):
    s = run.summary or {}
    be = s.get("block_energized_at") or {}
    sw = s.get("switch_closed_at") or {}
    fb = first_served(run)
    feeder_blocks = [b for b in be if b.startswith("B")]
    all_at = None
    if feeder_blocks and all(be[b] for b in feeder_blocks):
        all_at = max(be[b] for b in feeder_blocks)
    e = restored_energy(run) or {}
    dem = served_demand(run)
    dem_text = (f"; demand (load + HVAC) of served houses from their logs {dem['total']:.1f} kWh, "
                f"{dem['before_tg']:.1f} kWh before the TG returns") if dem else ""
    pen = s.get("penetration", (run.scenario or {}).get("gei_penetration_pct"))
    tg = run.tg_return_h()

    def t(b):
        return be.get(b) or "not energized"

    def house(h):
        return fb.get(h, "never" if fb or run.table("houses.csv") else "—") if h in run.house_bus() else "not in run"

    merged = s.get("islands_merged_at", sw.get("S7"))
    rows = [
        ("B4 and B11 energized (next to the GFMs)", "09:15", f"B4 {t('B4')}, B11 {t('B11')}"),
        ("B2, B7 (island 1) and B9 (island 2) energized", "09:30", f"B2 {t('B2')}, B7 {t('B7')}, B9 {t('B9')}"),
        ("B5 served", "from 10:00", t("B5")),
        ("all blocks energized", "by 10:00", all_at or "not all blocks"),
        ("islands merged through SSW S7", "10:15", merged or "not merged"),
        ("TG returns", "11:45", h_to_clock(tg) if tg is not None else "—"),
        ("TG resynchronized through S14", "12:00", s.get("tg_synchronized_at") or "not resynchronized"),
        ("GEI 50 and 99 connected", "by 09:15", f"50 {house(50)}, 99 {house(99)}"),
        ("GEI 59 connected", "09:45", house(59)),
        ("GEI 38 connected", "10:00", house(38)),
        ("restored load-hours", "5.36 MWh at 15 % GEI, 6.44 MWh at 100 % GEI",
         f"at {fmt(pen)} % GEI: summary restored_load_kwh {fmt(s.get('restored_load_kwh'))} kWh; "
         f"delivered to served houses (max(0, meter) × dt, houses.csv) {fmt(e.get('total'))} kWh, "
         f"{fmt(e.get('before_tg'))} kWh of it before the TG returns; signed net meter energy "
         f"{fmt(e.get('net_total'))} kWh{dem_text}"),
        ("houses restored per step", "more with 100 % GEI at every step before 12:00; at lower penetrations "
                                     "most houses come back after the TG", " ".join(map(str, houses_restored_per_step(run)))),
        ("frequency, RoCoF, nadir and voltages within limits", "yes (0.95–1.05 pu)",
         f"limit violations: {fmt(s.get('limit_violations'))}, refused commands: {fmt(s.get('refused_commands'))}, "
         f"min f {fmt(s.get('min_frequency_hz'))} Hz, max |RoCoF| {fmt(s.get('max_rocof_hz_per_s'))} Hz/s, "
         f"V {fmt(s.get('voltage_min_pu'))}–{fmt(s.get('voltage_max_pu'))} pu"),
    ]
    if sweep_rows:
        good = ok_rows(sweep_rows)
        pts = []
        for r in sorted(good, key=lambda r: (r["controller"], float(r["penetration"]))):
            pts.append(f"{r['controller']} {float(r['penetration']):g} %: {float(r['restored_load_kwh']):.1f} kWh "
                       f"({float(r['restored_load_kwh_before_tg']):.1f} before TG)")
        rows.append(("restored load-hours across penetrations (sweep)", "5.36 → 6.44 MWh from 15 % to 100 %",
                     "<br>".join(esc(p) for p in pts) or "no successful sweep run"))
    html_rows = [[esc(a), esc(b), c if "<br>" in str(c) else esc(c)] for a, b, c in rows]
    return table(html_rows, ["outcome", "paper", "this run"])


DIFFERENCES = """
<ul>
<li><b>Times</b>: this run reports an action at the start of the 15-minute step in which it was
applied (a switch commanded at step 09:00 closes at 09:00 and its block is served during
09:00–09:15; <code>blocks.csv</code> shows it energized at the next row, 09:15). The paper's
figures label the step at which the block is seen energized, so its times can read one step later.</li>
<li><b>Energy scale</b>: the GFMs are 24.5 kW each as in the paper's table, the PVs 12–44 kW, while
the houses peak at 10–15 kW each (85 houses, about 1 MW of peak demand). Before the TG returns
the feeder's sources cannot carry more than a few tens of kW of net demand, so the restored energy
is far below the paper's 5.36–6.44 MWh, which the paper's 24.5 kW sources could not have served
either; compare the trend across penetrations, not the magnitude.</li>
<li><b>Restored load</b> here is the energy the grid delivered to served houses
(<code>max(0, meter_kw) × dt</code> from <code>houses.csv</code>, as grid_sim's summary counts it):
houses with GEI, rooftop PV and batteries often export, receive nothing then, and help the GFMs
instead; the signed net meter energy is shown beside it. The paper counts the restored demand
P<sup>D</sup> of the houses.</li>
<li><b>Controller</b>: the summary's <code>controller</code> says whether this run used the paper's MPC
or the greedy baseline; the greedy baseline closes switches as soon as the interlocks allow, so
its switching times need not follow the paper's sequence.</li>
<li>Values the paper leaves open (BESS energy, inertia, damping, droop, limits, weather, load
profiles) are the scenario file's documented choices, shown above.</li>
</ul>
"""


def img_tag(path):
    data = base64.b64encode(pathlib.Path(path).read_bytes()).decode()
    return f"<img alt='{esc(path.name)}' src='data:image/png;base64,{data}'>"


def figure_html(f):
    if f.path is None:
        return f"<figure><h3>{esc(f.title or f.name)}</h3><p class='note'>not drawn: {esc(f.note)}</p></figure>"
    note = f"<p class='note'>{esc(f.note)}</p>" if f.note else ""
    return f"<figure><h3>{esc(f.title)}</h3>{img_tag(f.path)}<figcaption>{esc(f.path.name)}</figcaption>{note}</figure>"


def make_report(run_dir, sweep_dir=None, scenario=None):
    run_dir = pathlib.Path(run_dir)
    run = Run(run_dir, scenario)
    fig_dir = run_dir / "figures"
    figs = render_run(run, fig_dir)
    sweep_rows = None
    if sweep_dir:
        figs += render_sweep(sweep_dir, fig_dir)
        p = pathlib.Path(sweep_dir) / "sweep.csv"
        sweep_rows = read_sweep(p) if p.exists() else None
    s = run.summary
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>GEI black start: {esc(run_dir.name)}</title>"
             f"<style>{CSS}</style></head><body>",
             f"<h1>GEI-assisted black start — run report</h1><p>Run folder: <code>{esc(run_dir.resolve())}</code></p>"]
    if s is None:
        parts.append("<p class='note'>summary.json missing: the run did not finish; figures from the CSVs that exist.</p>")
    parts.append("<h2>Paper's reported outcomes beside this run</h2>")
    parts.append(paper_table(run, sweep_rows))
    parts.append("<h3>Where parameters and conventions differ</h3>" + DIFFERENCES)
    parts.append("<h2>Scenario parameters</h2>" + scenario_section(run))
    if s is not None:
        parts.append("<h2>Summary (summary.json)</h2>" +
                     table([[esc(k), fmt(v)] for k, v in s.items()], ["field", "value"]))
    parts.append("<h2>Figures</h2>")
    parts.extend(figure_html(f) for f in figs)
    missing = [f for f in figs if f.path is None]
    if missing:
        parts.append("<h3>Not drawn</h3><ul>" + "".join(f"<li>{esc(f.name)}: {esc(f.note)}</li>" for f in missing) +
                     "</ul>")
    parts.append("</body></html>")
    out = run_dir / "report.html"
    out.write_text("\n".join(parts))
    return out, figs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("--sweep", help="sweep folder with sweep.csv (adds the sweep figures)")
    ap.add_argument("--scenario", help="scenario file (default: found from the run folder)")
    a = parse_args(ap, argv)
    run_dir = pathlib.Path(a.run_dir)
    if not run_dir.is_dir():
        print(f"make_report.py: run folder '{run_dir}' not found", file=sys.stderr)
        return 2
    out, figs = make_report(run_dir, a.sweep, a.scenario)
    for f in figs:
        print(f"  {f.name}: {f.path if f.path else 'skipped'}{' (' + f.note + ')' if f.note else ''}")
    print(f"report: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
