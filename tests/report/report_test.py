#!/usr/bin/env python3
"""Figures and report from a short real run (five houses, 4 steps), and the sweep and
progress scripts. Usage: report_test.py TEST WORK_DIR (see TESTS below).

`run` is the fixture: it runs launch_scripts/run_scenario.sh on the five-house scenario
into WORK_DIR/run (DDS domain 140); the figure tests read that folder, never modify it
(they copy it when they need to remove files).
"""
import base64
import csv
import io
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import threading
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "launch_scripts"))
FIVE = ROOT / "tests/data/scenarios/five_houses.yaml"
PY = "/usr/bin/python3"

import matplotlib.image as mpimg  # noqa: E402

from plots.rundata import Run, clock_to_h, fnum  # noqa: E402
from plots.figures import RUN_FIGURES  # noqa: E402
import make_report  # noqa: E402
import progress  # noqa: E402

RUN_FIGURE_NAMES = [fn.__name__.removeprefix("fig_") for fn in RUN_FIGURES]
# Figures whose input a run may lack today (AC power flow, frequency check): drawn when the
# file has rows, else skipped with a note naming the file.
OPTIONAL = {"voltages": "voltages.csv", "frequency_check": "frequency_check.csv"}


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def run_dir(work):
    d = work / "run"
    check((d / "summary.json").exists(), f"{d}/summary.json missing: the fixture test report_run must pass first")
    return d


def copy_run(work, name):
    dst = work / name
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(run_dir(work), dst, ignore=shutil.ignore_patterns("figures", "report.html"))
    return dst


def png_nontrivial(path, name):
    """Not blank: enough pixels away from the background and some spread of values."""
    img = mpimg.imread(path)[..., :3]
    check(img.shape[0] > 200 and img.shape[1] > 300, f"{name}: image {img.shape} too small")
    ink = (img.mean(axis=2) < 0.9).mean()
    check(ink > 0.01, f"{name}: only {ink:.2%} non-white pixels (blank figure?)")
    check(img.std() > 0.05, f"{name}: pixel standard deviation {img.std():.3f} (blank figure?)")
    colours = len({tuple(p) for p in (img[::7, ::7] * 255).astype(int).reshape(-1, 3)})
    check(colours > 8, f"{name}: only {colours} colours")


def report_embeds(report, pngs):
    text = report.read_text()
    check(text.startswith("<!DOCTYPE html>"), "report.html is not an HTML document")
    check("src='http" not in text and 'src="http' not in text, "report.html loads an external resource")
    for p in pngs:
        b64 = base64.b64encode(p.read_bytes()).decode()
        check(b64 in text, f"report.html does not embed {p.name}")
    return text


# ---------------------------------------------------------------------------------------
def t_run(work):
    out = work / "run"
    if out.exists():
        shutil.rmtree(out)
    cmd = [str(ROOT / "launch_scripts/run_scenario.sh"), str(FIVE), "--out", str(out), "--domain", "140"]
    print("$", " ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    print(p.stdout)
    check(p.returncode == 0, f"run_scenario exit code {p.returncode}")
    check((out / "summary.json").exists(), "no summary.json")


def t_figures_from_run(work):
    """Every figure whose input exists is drawn, non-blank, from the CSVs' own values, and
    embedded in report.html; a figure whose optional input is missing is skipped with a note."""
    d = copy_run(work, "figures_run")
    p = subprocess.run([PY, str(ROOT / "launch_scripts/make_report.py"), str(d)], capture_output=True, text=True,
                       timeout=300)
    print(p.stdout, p.stderr)
    check(p.returncode == 0, f"make_report exit code {p.returncode}")
    pngs = []
    for name in RUN_FIGURE_NAMES:
        png = d / "figures" / f"{name}.png"
        if name in OPTIONAL and not rows_or_none(d / OPTIONAL[name]):
            check(not png.exists(), f"{name}.png drawn without {OPTIONAL[name]}")
            check(f"{OPTIONAL[name]} missing or empty" in p.stdout, f"{name}: no note naming {OPTIONAL[name]}")
            continue
        check(png.exists(), f"{name}.png not written")
        png_nontrivial(png, name)
        pngs.append(png)
    check(len(pngs) >= 7, f"only {len(pngs)} figures drawn")
    text = report_embeds(d / "report.html", pngs)
    for needle in ("5.36 MWh", "6.44 MWh", "10:15", "11:45", "12:00", "B4 and B11", "Scenario parameters",
                   "BESS1", "restored_load_kwh"):
        check(needle in text, f"report.html lacks '{needle}'")
    for name, fname in OPTIONAL.items():
        if not rows_or_none(d / fname):
            check(f"{fname} missing or empty" in text, f"report.html does not say why {name} is missing")

    # The plotted data are the CSVs' values.
    run = Run(d)
    from plots import figures as F
    figs_dir = work / "figures_check"
    gfm = rows(d / "gfm.csv")
    f = F.fig_gfm_frequency(run, figs_dir)
    for g, series in f.data.items():
        csv_f = [float(r["f_hz"]) for r in gfm if r["gfm"] == g]
        check(series["f_hz"] == csv_f, f"gfm_frequency: {g} plotted {series['f_hz']} != gfm.csv {csv_f}")
    houses = rows(d / "houses.csv")
    f = F.fig_house_tracking(run, figs_dir)
    for h, series in f.data.items():
        csv_m = [float(r["meter_kw"]) for r in houses if int(r["house"]) == h]
        check(series["meter_kw"] == csv_m, f"house_tracking: house {h} meter differs from houses.csv")
    f = F.fig_load_per_block(run, figs_dir)
    total_plotted = sum(sum(v) for v in f.data["p_kw"].values())
    total_csv = sum(float(r["meter_kw"]) for r in houses if r["served"] == "1")
    check(abs(total_plotted - total_csv) < 1e-9, f"load_per_block: {total_plotted} kW plotted, {total_csv} in houses.csv")
    check(f.data["demand_kw"] is not None, "load_per_block: no demand panel although the house logs exist")
    demand_logs = sum(float(r["load_kw"]) + float(r["hvac_kw"]) for lp in (d / "houses").glob("house_*/log.csv")
                      for r in rows(lp) if r["served"] == "1")
    demand_plotted = sum(sum(v) for v in f.data["demand_kw"].values())
    check(abs(demand_plotted - demand_logs) < 1e-6, f"load_per_block: demand {demand_plotted} != logs {demand_logs}")
    f = F.fig_cranking_path(run, figs_dir)
    check(f.data["edges_drawn"] > 100, f"cranking_path: only {f.data['edges_drawn']} feeder branches drawn")
    summary = json.loads((d / "summary.json").read_text())
    for b, t in summary["block_energized_at"].items():
        check(f.data["energized_h"].get(b) == clock_to_h(t), f"cranking_path: block {b} time differs from summary")


def rows_or_none(path):
    return rows(path) if path.exists() else None


def t_data_in_range(work):
    """The values the figures show are physically in range for this short run."""
    d = run_dir(work)
    run = Run(d)
    from plots import figures as F
    out = work / "range_check"
    lim = run.limits()
    f = F.fig_house_inside(run, out)
    cmin, cmax = f.data["comfort_c"]
    for x in f.data["room_temp_c"]:
        check(cmin - 0.5 <= x <= cmax + 0.5, f"house 38: room {x} C outside comfort band {cmin}-{cmax} C")
    for k in ("hvac_kw", "pv_kw", "load_kw"):
        for x in f.data[k]:
            check(-1e-6 <= x <= 20.0, f"house 38: {k} {x} kW outside 0-20 kW")
    f = F.fig_dispatch(run, out)
    check(f.path is not None, f"dispatch not drawn: {f.note}")
    for h, s in f.data.items():
        if not s["served"]:
            check(all(abs(p) < 1e-9 for p in s["p_ref_kw"]), f"house {h}: unserved but dispatched {s['p_ref_kw']}")
            continue
        check(s["range_kw"] is not None, f"house {h}: no range at {s['at']}")
        for p, lo, hi in zip(s["p_ref_kw"], *s["range_kw"]):
            check(lo - 1e-6 <= p <= hi + 1e-6, f"house {h} at {s['at']}: dispatch {p} outside its range [{lo}, {hi}]")
    f = F.fig_voltages(run, out)
    if f.path:
        for b in f.data["v_min"]:
            check(0.9 <= f.data["v_min"][b] and f.data["v_max"][b] <= 1.1, f"block {b}: voltages outside 0.9-1.1 pu")
    # Last, so that a failure here says the rest is in range: the GFMs within their rating
    # and charge, their frequencies within 59-61 Hz.
    f = F.fig_gfm_power(run, out)
    rated = {g["name"]: g for g in run.scenario["gfms"]}
    for g, s in f.data.items():
        s_r = float(rated[g]["s_rated_kva"])
        for p, q in zip(s["p_kw"], s["q_kvar"]):
            check(math.hypot(p, q) <= 1.05 * s_r, f"{g}: |S| = {math.hypot(p, q):.1f} kVA beyond its {s_r} kVA rating")
        for x in s["soc"]:
            check(0.0 <= x <= 1.0, f"{g}: state of charge {x} outside 0-1")
    f = F.fig_gfm_frequency(run, out)
    for g, s in f.data.items():
        for x in s["f_hz"] + s["nadir_hz"]:
            check(59.0 <= x <= 61.0, f"{g}: frequency {x} Hz outside 59-61 Hz")
        for x in s["rocof_hz_s"]:
            check(abs(x) <= 3 * lim.get("rocof_hz_per_s", 2.0), f"{g}: RoCoF {x} Hz/s implausible")


def t_missing_inputs(work):
    """Optional inputs missing or empty: figures skipped with notes, the rest drawn, no crash."""
    d = copy_run(work, "missing_run")
    for name in ("voltages.csv", "FlexibilityRange.csv", "summary.json"):
        (d / name).unlink(missing_ok=True)
    shutil.rmtree(d / "houses", ignore_errors=True)
    (d / "frequency_check.csv").write_text("step,time,gfm,island,tg_tied,dp_kw,sim_nadir_hz,pred_nadir_hz\n")  # header only
    gfm_header = (d / "gfm.csv").read_text().splitlines()[0]
    (d / "gfm.csv").write_text(gfm_header + "\n")
    p = subprocess.run([PY, str(ROOT / "launch_scripts/make_report.py"), str(d), "--scenario", str(FIVE)],
                       capture_output=True, text=True, timeout=300)
    print(p.stdout, p.stderr)
    check(p.returncode == 0, f"make_report exit code {p.returncode} with inputs missing")
    text = (d / "report.html").read_text()
    for fig, why in (("voltages", "voltages.csv"), ("flex_ranges", "FlexibilityRange.csv"),
                     ("house_inside", "house_38/log.csv"), ("gfm_frequency", "gfm.csv"),
                     ("frequency_check", "frequency_check.csv")):
        check(not (d / "figures" / f"{fig}.png").exists(), f"{fig} drawn although {why} is missing")
        check(why in text, f"report.html does not name the missing {why}")
    check("summary.json missing" in text, "report.html does not say summary.json is missing")
    for fig in ("cranking_path", "load_per_block", "dispatch", "house_tracking"):
        png = d / "figures" / f"{fig}.png"
        check(png.exists(), f"{fig} not drawn from the inputs that exist")
        png_nontrivial(png, fig)
    check("failed:" not in p.stdout, f"a figure raised: {p.stdout}")
    # No scenario file at all: the map needs it and says so.
    d2 = copy_run(work, "no_scenario_run")
    s = json.loads((d2 / "summary.json").read_text())
    s["scenario"] = "no_such_scenario"
    (d2 / "summary.json").write_text(json.dumps(s))
    p = subprocess.run([PY, str(ROOT / "launch_scripts/make_report.py"), str(d2)], capture_output=True, text=True,
                       timeout=300)
    check(p.returncode == 0, f"make_report exit code {p.returncode} without a scenario file")
    check("scenario file not found" in (d2 / "report.html").read_text(), "no note on the missing scenario")
    check((d2 / "figures/gfm_frequency.png").exists(), "gfm_frequency needs no scenario but was not drawn")


def t_optional_figures(work):
    """The voltage and frequency-check figures from inputs in the recorder's format. The run
    has no such files yet, so this test writes them from the run's own buses and GFM rows
    (a format check of the renderers, not results): they must be drawn and show those values."""
    d = copy_run(work, "optional_run")
    run = Run(d)
    blocks = rows(d / "blocks.csv")
    energized = {(r["time"], r["block"]) for r in blocks if r["energized"] == "1"}
    lines = ["step,time,bus,phase,v_pu"]
    expect = {}
    for (t, b) in sorted(energized):
        for i, bus in enumerate(run.blocks()[b]):
            v = 0.97 + 0.001 * (i % 20)
            lines.append(f"0,{t},{bus},1,{v}")
            expect[b] = (min(expect.get(b, (9, 0))[0], v), max(expect.get(b, (9, 0))[1], v))
    (d / "voltages.csv").write_text("\n".join(lines) + "\n")
    # grid_sim's columns (GridSimApp: frequency_check.csv)
    fc = ["step,time,gfm,island,tg_tied,dp_kw,sim_nadir_hz,pred_nadir_hz,sim_rocof_hz_s,pred_rocof_hz_s,"
          "sim_qss_hz,pred_qss_hz"]
    for r in rows(d / "gfm.csv"):
        fc.append(f"{r['step']},{r['time']},{r['gfm']},0,0,{r['p_kw']},{r['nadir_hz']},{float(r['nadir_hz']) - 0.01},"
                  f"{r['rocof_hz_s']},{float(r['rocof_hz_s']) * 0.9},{r['f_hz']},{float(r['f_hz']) + 0.01}")
    (d / "frequency_check.csv").write_text("\n".join(fc) + "\n")
    p = subprocess.run([PY, str(ROOT / "launch_scripts/make_report.py"), str(d)], capture_output=True, text=True,
                       timeout=300)
    print(p.stdout, p.stderr)
    check(p.returncode == 0, f"make_report exit code {p.returncode}")
    pngs = [d / "figures/voltages.png", d / "figures/frequency_check.png"]
    for png in pngs:
        check(png.exists(), f"{png.name} not drawn")
        png_nontrivial(png, png.name)
    report_embeds(d / "report.html", pngs)
    from plots import figures as F
    f = F.fig_voltages(Run(d), work / "optional_check")
    for b, (lo, hi) in expect.items():
        check(abs(f.data["v_min"][b] - lo) < 1e-12 and abs(f.data["v_max"][b] - hi) < 1e-12,
              f"voltages: block {b} plotted {f.data['v_min'][b]}-{f.data['v_max'][b]}, expected {lo}-{hi}")
    f = F.fig_frequency_check(Run(d), work / "optional_check")
    gfm = rows(d / "gfm.csv")
    for g, s in f.data.items():
        check(s["nadir_sim"] == [float(r["nadir_hz"]) for r in gfm if r["gfm"] == g], f"frequency_check: {g} nadir")
        check(s["qss_pred"] == [float(r["f_hz"]) + 0.01 for r in gfm if r["gfm"] == g], f"frequency_check: {g} QSS")


def t_sweep_small(work):
    """sweep.sh at two penetrations on the five-house scenario, with mpc and greedy: a run
    that fails (mpc while it is not available) is recorded as failed, the others give rows
    with the restored energy recomputed from houses.csv, and the sweep figures are drawn."""
    out = work / "sweep"
    if out.exists():
        shutil.rmtree(out)
    cmd = [str(ROOT / "launch_scripts/sweep.sh"), "--penetrations", "15,100", "--seeds", "1", "--controllers",
           "mpc,greedy", "--scenario", str(FIVE), "--out", str(out), "--domain-base", "141"]
    print("$", " ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
    print(p.stdout)
    check(p.returncode in (0, 1), f"sweep.sh exit code {p.returncode}")
    check("run 4 of 4" in p.stdout and "estimated remaining" in p.stdout, "no progress lines")
    rs = rows(out / "sweep.csv")
    check(len(rs) == 4, f"{len(rs)} rows in sweep.csv, expected 4")
    check({(r["controller"], r["penetration"]) for r in rs} ==
          {("mpc", "15"), ("mpc", "100"), ("greedy", "15"), ("greedy", "100")}, "sweep.csv combinations")
    failed = [r for r in rs if r["status"] != "ok"]
    check((p.returncode == 0) == (not failed), "exit code does not reflect failed runs")
    greedy = [r for r in rs if r["controller"] == "greedy"]
    check(all(r["status"] == "ok" for r in greedy), f"greedy runs failed: {[r['status'] for r in greedy]}")
    for r in rs:
        if r["status"] != "ok":
            continue
        run = Run(r["run_dir"])
        sc = run.scenario
        check(float(sc["gei_penetration_pct"]) == float(r["penetration"]), "variant penetration not applied")
        check(sc["controller"] == r["controller"], "variant controller not applied")
        check(pathlib.Path(sc["feeder"]).is_absolute(), "variant feeder path not absolute")
        summary = json.loads((pathlib.Path(r["run_dir"]) / "summary.json").read_text())
        check(summary["controller"] == r["controller"], "run used another controller")
        houses = rows(pathlib.Path(r["run_dir"]) / "houses.csv")
        tg = clock_to_h(sc["transmission_grid"]["returns_at"])
        e = sum(max(0.0, float(h["meter_kw"])) * 0.25 for h in houses
                if h["served"] == "1" and clock_to_h(h["time"]) < tg)
        check(abs(float(r["restored_load_kwh_before_tg"]) - e) < 1e-3, "restored_load_kwh_before_tg differs from houses.csv")
        check(r["houses_restored"].split() == [str(x) for x in summary["houses_restored"]], "houses_restored")
        check((pathlib.Path(r["run_dir"]) / "report.html").exists(), "no report.html in the sweep run")
    png = out / "figures/sweep_restored.png"
    check(png.exists(), "sweep_restored.png not drawn")
    png_nontrivial(png, "sweep_restored")
    ok_ctl = {r["controller"] for r in rs if r["status"] == "ok"}
    if ok_ctl == {"mpc", "greedy"}:
        png_nontrivial(out / "figures/sweep_mpc_vs_greedy.png", "sweep_mpc_vs_greedy")
    else:
        check(not (out / "figures/sweep_mpc_vs_greedy.png").exists(), "mpc_vs_greedy drawn without both controllers")
        check("sweep_mpc_vs_greedy: skipped" in p.stdout, "no note for the missing MPC runs")
        # Format check of the MPC-versus-greedy renderer while the MPC is not available: the
        # greedy rows copied under the name mpc (not a result), the figure must show them.
        fake = work / "sweep_format"
        fake.mkdir(exist_ok=True)
        copies = [dict(r, controller="mpc") for r in rs if r["controller"] == "greedy"]
        with open(fake / "sweep.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rs[0].keys()))
            w.writeheader()
            w.writerows([r for r in rs if r["controller"] == "greedy"] + copies)
        from plots.sweep_figures import render_sweep
        figs = {f.name: f for f in render_sweep(fake)}
        m = figs["sweep_mpc_vs_greedy"]
        check(m.path is not None, f"sweep_mpc_vs_greedy not drawn: {m.note}")
        png_nontrivial(m.path, "sweep_mpc_vs_greedy")
        check(m.data["mpc"]["before_tg_kwh"] == m.data["greedy"]["before_tg_kwh"], "mpc_vs_greedy data")


def t_progress(work):
    """progress.py follows a growing grid_sim.log: one line per step with k of K, elapsed and
    an estimate; it ends on 'run finished'."""
    d = work / "progress_run"
    (d / "logs").mkdir(parents=True, exist_ok=True)
    log = d / "logs/grid_sim.log"
    log.write_text("[06:00:00.000] [grid_sim] [info] waiting for 6 participants\n")
    now = [0.0]

    def writer():
        for k in range(1, 5):
            time.sleep(0.3)
            now[0] = 10.0 * k  # simulated wall clock: 10 s per step
            with open(log, "a") as f:
                f.write(f"[06:00:0{k}.000] [grid_sim] [info] step {k}/4 09:{15 * (k - 1):02d}: 3 blocks energized\n")
        time.sleep(0.3)
        with open(log, "a") as f:
            f.write("[06:00:09.000] [grid_sim] [info] run finished; summary in x\n")

    th = threading.Thread(target=writer)
    th.start()
    buf = io.StringIO()
    rc = progress.follow(d, None, None, 0.05, out=buf, clock=lambda: now[0])
    th.join()
    out = buf.getvalue().splitlines()
    print("\n".join(out))
    check(rc == 0, f"progress rc {rc}")
    check(len(out) == 5, f"{len(out)} lines, expected 4 steps + end")
    check(out[0].startswith("step 1 of 4 (09:00)"), out[0])
    check("step 3 of 4 (09:30) done, elapsed 0:30, estimated remaining 0:10" in out[2], out[2])
    check(out[-1].startswith("run finished"), out[-1])
    # An explicit total overrides the log's K; a dead --pid ends the follow.
    buf = io.StringIO()
    log.write_text("[x] step 1/4 09:00: y\n")
    rc = progress.follow(d, 8, 2 ** 22 + 12345, 0.05, out=buf)
    check("step 1 of 8" in buf.getvalue() and "run ended" in buf.getvalue(), buf.getvalue())
    # SIGTERM (how a script stops it after the run): reads the log once more, then ends.
    import signal
    pr = subprocess.Popen([PY, str(ROOT / "launch_scripts/progress.py"), str(d), "--interval", "0.2"],
                          stdout=subprocess.PIPE, text=True)
    time.sleep(1.0)
    with open(log, "a") as f:
        f.write("[x] step 2/4 09:15: y\n")
    pr.send_signal(signal.SIGTERM)
    try:
        so, _ = pr.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        pr.kill()
        fail("progress.py did not end on SIGTERM")
    check(pr.returncode == 0, f"progress.py exit code {pr.returncode} on SIGTERM")
    check("step 1 of 4" in so and "step 2 of 4" in so, f"lines before SIGTERM lost: {so!r}")


TESTS = {"run": t_run, "figures_from_run": t_figures_from_run, "data_in_range": t_data_in_range,
         "missing_inputs": t_missing_inputs, "optional_figures": t_optional_figures, "sweep_small": t_sweep_small,
         "progress": t_progress}

if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in TESTS:
        print(f"usage: report_test.py {{{'|'.join(TESTS)}}} WORK_DIR")
        sys.exit(2)
    work = pathlib.Path(sys.argv[2])
    work.mkdir(parents=True, exist_ok=True)
    TESTS[sys.argv[1]](work)
    print("PASS", sys.argv[1])
