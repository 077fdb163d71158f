#!/usr/bin/env python3
"""Process-level tests: grid_sim, the utility and house agents over real DDS.

Each test runs launch_scripts/run_scenario.sh on a small scenario in a fresh folder and
checks what the recorder wrote. Usage: integration.py TEST (see TESTS below).
"""
import atexit
import csv
import json
import os
import pathlib
import shutil
import subprocess
import time
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIVE = ROOT / "tests/data/scenarios/five_houses.yaml"
HOUSES = [38, 50, 59, 90, 99]
# Wall-clock fields: the only ones two runs may differ in.
WALL_FIELDS = ("wall_s", "timing")


# Scratch folders (runs, scenario variants) are removed when the test passes and kept for a
# look when it fails (fail() or an uncaught exception).
_scratch = []
_failed = False


def scratch(prefix):
    d = pathlib.Path(tempfile.mkdtemp(prefix=prefix))
    _scratch.append(d)
    return d


def _keep_on_exception(kind, value, tb):
    global _failed
    _failed = True
    sys.__excepthook__(kind, value, tb)


sys.excepthook = _keep_on_exception


@atexit.register
def _remove_scratch():
    if _failed:
        if _scratch:
            print("kept for a look: " + " ".join(str(d) for d in _scratch))
        return
    for d in _scratch:
        shutil.rmtree(d, ignore_errors=True)


def fail(msg):
    global _failed
    _failed = True
    print("FAIL:", msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def rows(run, name):
    with open(run / name, newline="") as f:
        return list(csv.DictReader(f))


def variant(text_changes, name):
    """A copy of the five-house scenario with absolute data paths and some changes."""
    text = FIVE.read_text()
    text = text.replace("../../../data", str(ROOT / "data"))
    for old, new in text_changes:
        check(old in text, f"scenario variant: '{old}' not found")
        text = text.replace(old, new)
    path = scratch("gei_it_") / f"{name}.yaml"
    path.write_text(text)
    return path


def run(scenario, domain, *extra, expect_rc=0):
    out = scratch("gei_run_")
    # GEI_TEST_DISCOVERY=simple runs the tests without the Discovery Server.
    cmd = [str(ROOT / "launch_scripts/run_scenario.sh"), str(scenario), "--out", str(out),
           "--domain", str(domain), "--discovery", os.environ.get("GEI_TEST_DISCOVERY", "server"), *extra]
    print("$", " ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    print(p.stdout)
    check(p.returncode == expect_rc, f"run_scenario exit code {p.returncode}, expected {expect_rc}")
    return out


def test_lockstep_sequence():
    """grid_sim + utility + 5 agents for 4 steps: the message sequence, step by step."""
    r = run(FIVE, 131)
    check_lockstep_sequence(r)
    # A house's private files are its owner's only.
    for h in HOUSES:
        for d in (r / "houses", r / f"houses/house_{h}"):
            check(d.stat().st_mode & 0o777 == 0o700, f"{d.name}/ is {oct(d.stat().st_mode & 0o777)}, expected 0o700")
        for f in (r / f"houses/house_{h}/log.csv", r / f"houses/house_{h}/state", r / f"logs/house_{h}.log"):
            check(f.stat().st_mode & 0o777 == 0o600, f"{f.name} is {oct(f.stat().st_mode & 0o777)}, expected 0o600")
    print("PASS lockstep sequence")


def check_lockstep_sequence(r):
    """The five-house scenario's recorded message sequence, step by step."""
    s = json.loads((r / "summary.json").read_text())
    check(s["steps"] == 4 and s["houses"] == 5, f"summary steps/houses: {s['steps']}/{s['houses']}")
    check(s["absent_houses"] == [], f"no house may be absent: {s['absent_houses']}")
    # The phases' wall times step by step (the benchmarks' medians and first steps) add up
    # to their sums.
    for name, total_s in s["timing"]["phase_wall_s"].items():
        per = s["timing"]["phase_step_ms"][name]
        check(len(per) == 4 and all(x >= 0 for x in per) and abs(sum(per) / 1000 - total_s) < 1e-3,
              f"phase '{name}': step times {per} ms do not add up to {total_s} s over 4 steps")
    clock = rows(r, "SimClock.csv")
    done = rows(r, "StepDone.csv")
    ranges = rows(r, "FlexibilityRange.csv")
    plans = rows(r, "ControlPlan.csv")
    dispatch = rows(r, "DispatchSignal.csv")
    meter = rows(r, "MeterReading.csv")
    status = rows(r, "MeterStatus.csv")
    for k in range(4):
        ks = str(k)
        phases = [c["phase"] for c in clock if c["step"] == ks]
        check(phases == ["2", "3", "4"], f"step {k}: clock phases {phases}, expected 2,3,4")
        # Phase 3 ends on the utility's StepDone; in phases 2 and 4 a house's range and
        # meter reading stand for its StepDone, which it sends only with a note.
        got = sorted(d["participant"] for d in done if d["step"] == ks and d["phase"] == "3")
        check(got == ["utility"], f"step {k} phase 3: StepDone from {got}, expected the utility's")
        for phase in ("2", "4"):
            for d in done:
                if d["step"] == ks and d["phase"] == phase:
                    check(d["participant"] in [f"house_{h}" for h in HOUSES] and d["note"] != "",
                          f"step {k} phase {phase}: a StepDone without a note from {d['participant']}")
        check(all(d["ok"] == "1" for d in done if d["step"] == ks),
              f"step {k}: a StepDone says not ok")
        rk = [x for x in ranges if x["step"] == ks]
        check(len(rk) == 5 * 12, f"step {k}: {len(rk)} range rows, expected 5 houses x 12 intervals")
        check(all(float(x["lower_kw"]) <= float(x["upper_kw"]) + 1e-9 for x in rk), f"step {k}: lower > upper")
        check(sum(1 for p in plans if p["step"] == ks and p["kind"] == "solve") == 1, f"step {k}: one plan")
        dk = [x for x in dispatch if x["step"] == ks]
        check(len(dk) == 5 * 12, f"step {k}: {len(dk)} dispatch rows")
        mk = {int(x["house_id"]): float(x["p_kw"]) for x in meter if x["step"] == ks}
        check(sorted(mk) == HOUSES, f"step {k}: meter readings from {sorted(mk)}")
        served = {int(x["house_id"]) for x in status if x["step"] == ks and x["energized"] == "1"}
        first = {int(x["house_id"]): (float(x["lower_kw"]), float(x["upper_kw"])) for x in rk if x["interval"] == "1"}
        for h in HOUSES:
            # An unserved house draws nothing from the grid; a served one draws (or, with
            # GEI, may export) its dispatch, give or take forecast error (a GEI house's
            # battery takes it unless at a limit), within what its range allowed.
            if h in served:
                lo, up = first[h]
                d1 = next(float(x["p_ref_kw"]) for x in dk if int(x["house_id"]) == h and x["interval"] == "1")
                check(lo - 2.0 <= mk[h] <= up + 2.0 and abs(mk[h] - d1) <= 1.0,
                      f"step {k}: served house {h} draws {mk[h]} kW, dispatched {d1} kW, range [{lo}, {up}]")
            else:
                check(mk[h] == 0, f"step {k}: unserved house {h} draws {mk[h]} kW")
        # Dispatch is all zero for unserved houses.
        for x in dk:
            if x["served"] == "0":
                check(float(x["p_ref_kw"]) == 0.0, f"step {k}: unserved house {x['house_id']} has a dispatch")
    # Energized blocks stay energized; the GFM blocks are energized from the start.
    blocks = rows(r, "blocks.csv")
    by_block = {}
    for b in blocks:
        by_block.setdefault(b["block"], []).append(int(b["energized"]))
    for name, seq in by_block.items():
        check(all(a <= b for a, b in zip(seq, seq[1:])), f"block {name} de-energized: {seq}")
    check(by_block["G1"][0] == 1 and by_block["G2"][0] == 1, "GFM blocks energized at 09:00")
    check(s["block_energized_at"]["B4"] is not None, "B4 (next to BESS1) energized")
    check(len(s["houses_restored"]) == 4, "houses_restored has one count per step")
    # GridEvents: the step in aggregate for viewers, consistent with the summary.
    ev = rows(r, "GridEvents.csv")
    check([int(e["step"]) for e in ev] == [0, 1, 2, 3], f"GridEvents steps {[e['step'] for e in ev]}")
    check([int(e["houses_served"]) for e in ev] == s["houses_restored"], "GridEvents houses served = summary")
    kwh = [float(e["restored_kwh"]) for e in ev]
    check(all(a <= b for a, b in zip(kwh, kwh[1:])) and abs(kwh[-1] - s["restored_load_kwh"]) < 1e-3,
          f"GridEvents restored energy {kwh} vs summary {s['restored_load_kwh']}")
    check("switch S5 closed" in ev[0]["events"], f"step 0 events: {ev[0]['events']!r}")


def test_deterministic():
    """Two runs of the same scenario and seed, one over the Discovery Server, one by unicast
    discovery with the houses on three participants of each hub (groups of 2): identical
    files but for wall-clock fields."""
    os.environ["GEI_DDS_HOUSES_PER_GROUP"] = "2"
    try:
        unicast = run(FIVE, 33, "--discovery", "unicast")  # ports below the ephemeral range
    finally:
        del os.environ["GEI_DDS_HOUSES_PER_GROUP"]
    check("the houses' topics on 3 participant(s)" in (unicast / "logs/grid_sim.log").read_text(),
          "grid_sim did not carry the houses on 3 participants")
    files = check_same_results(run(FIVE, 132), unicast)
    print(f"PASS deterministic ({len(files)} CSV files and summary.json identical; Discovery Server and unicast)")


def check_same_results(a, b):
    """Two run folders hold the same CSVs and summary apart from wall-clock fields."""
    files = sorted(p.name for p in a.glob("*.csv"))
    check(len(files) >= 10, f"only {files} recorded")
    for name in files:
        check((a / name).read_bytes() == (b / name).read_bytes(), f"{name} differs between the two runs")
    sa, sb = (json.loads((x / "summary.json").read_text()) for x in (a, b))
    for key in WALL_FIELDS:
        sa.pop(key, None)
        sb.pop(key, None)
    if sa != sb:
        diff = [k for k in sorted(set(sa) | set(sb)) if sa.get(k) != sb.get(k)]
        fail(f"summary.json differs apart from wall-clock fields, in {diff}")
    return files


def test_house_never_starts():
    """A house that never starts is named at the start-up deadline; the run goes on."""
    sc = variant([("startup_deadline_s: 15", "startup_deadline_s: 4")], "never")
    r = run(sc, 134, "--skip-house", "90")
    s = json.loads((r / "summary.json").read_text())
    absent = {a["house"]: a for a in s["absent_houses"]}
    check(list(absent) == [90], f"absent houses {list(absent)}, expected [90]")
    log = (r / "logs/grid_sim.log").read_text()
    check("house_90 missing at the deadline" in log, "grid_sim log names house_90")
    meter = rows(r, "MeterReading.csv")
    check(all(m["house_id"] != "90" for m in meter), "no reading from the absent house")
    check(len({m["step"] for m in meter}) == 4, "the run went on for 4 steps")
    print("PASS house never starts")


def test_house_joins_again():
    """A house whose endpoints the utility never matches (there is none) says what is
    unmatched, joins the bus again with a new participant runtime.join_wait_s later, three
    times, then goes on; stopped by its PID."""
    sc = variant([("startup_deadline_s: 15", "startup_deadline_s: 15\n  join_wait_s: 1")], "join")
    out = scratch("gei_run_")
    bin_dir = ROOT / "build/bin"
    env = {k: v for k, v in os.environ.items() if not k.startswith("GEI_")}
    common = ["--scenario", str(sc), "--domain", "139", "--out", str(out)]
    procs = [subprocess.Popen([str(bin_dir / "grid_sim"), "run", *common], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT),
             subprocess.Popen([str(bin_dir / "gei_agent"), "run", *common, "--house", "59"], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)]
    log = out / "logs/house_59.log"
    try:
        deadline = time.time() + 30
        while time.time() < deadline and "going on" not in (log.read_text() if log.exists() else ""):
            time.sleep(0.5)
    finally:
        for p in procs:
            p.kill()
            p.wait()
    text = log.read_text() if log.exists() else ""
    again = text.count("joining the bus again with a new participant")
    check(again == 3, f"joined again {again} times, expected 3:\n{text}")
    last = [line for line in text.splitlines() if "still not matched with" in line]
    check(len(last) == 1 and "after 4 attempts; going on" in last[0], f"after its retries it goes on, and says so:\n{text}")
    # By then grid_sim (which is there) has matched everything; the utility (which is not) nothing.
    grid_sim_endpoints = ("grid_sim's clock", "grid_sim's MeterStatus", "grid_sim's MeterReading", "grid_sim's StepDone")
    check("the utility's DispatchSignal, a FlexibilityRange reader" in last[0] and not any(e in last[0] for e in grid_sim_endpoints),
          f"the last attempt names the utility's endpoints only: {last[0]}")
    print("PASS house joins again (3 times, then goes on)")


def test_house_dies_mid_run():
    """A house killed mid-run is named at the next barrier deadline; the run goes on."""
    sc = variant([("pacing_s: 0", "pacing_s: 1.5"), ("phase_deadline_s: 10", "phase_deadline_s: 3")], "dies")
    r = run(sc, 135, "--kill-house", "59", "--kill-after", "4")
    s = json.loads((r / "summary.json").read_text())
    absent = {a["house"]: a for a in s["absent_houses"]}
    check(list(absent) == [59], f"absent houses {list(absent)}, expected [59]")
    check(absent[59]["since_step"] >= 0, "it died after the start")
    meter = rows(r, "MeterReading.csv")
    steps_59 = {int(m["step"]) for m in meter if m["house_id"] == "59"}
    check(len(steps_59) < 4, f"house 59 read in steps {sorted(steps_59)}")
    check(len({m["step"] for m in meter}) == 4, "the run went on for 4 steps")
    check(sorted({int(m["house_id"]) for m in meter if m["step"] == "3"}) == [38, 50, 90, 99],
          "the other houses carried on")
    print("PASS house dies mid-run")


def test_mpc_repair():
    """The MPC's check of each plan's first interval (PlanVerifier): with no planning
    margin and a check that wants 40 % of every frequency limit free, the MILP's first
    plans fail it in simulation and are repaired; what grid_sim then records keeps the
    limits, and the repairs are counted in the summary."""
    # 30 s a step: room for repairs after the first solve (about 8 s here).
    scenario = variant([("controller: greedy", "controller: mpc"), ("time_limit_s: 8", "time_limit_s: 30"),
                        ("  threads: 2\n", "  threads: 2\n  frequency_margin: 0\n  verify_tolerance: 0.4\n")],
                       "mpc_repair")
    out = run(scenario, 134)
    s = json.loads((out / "summary.json").read_text())
    mpc = s.get("mpc") or {}
    check(mpc.get("repairs", 0) >= 1, f"no plan was repaired: {mpc}")
    check(s["limit_violations"]["total"] == 0, f"limit violations: {s['limit_violations']}")
    log = (out / "logs/utility.log").read_text()
    check("passed the frequency check" in log, "no repair passed the frequency check")
    # Every recorded interval within 60 % of the limits, as the check asked.
    for r in rows(out, "frequency_check.csv"):
        if r["tg_tied"] == "1":
            continue
        check(abs(float(r["sim_rocof_hz_s"])) <= 0.6 * 2.0 + 0.05,
              f"step {r['step']} {r['gfm']}: RoCoF {r['sim_rocof_hz_s']} Hz/s above what the check allowed")
    print(f"PASS mpc_repair ({mpc['repairs']} repairs, {mpc.get('fallbacks', 0)} fallbacks, no violation)")


def test_gfm_trip():
    """A GFM whose battery reaches its floor trips: BESS1 starts 0.005 kWh above its floor,
    so whatever it supplies takes it there (the houses are passive: a GEI house the greedy
    dispatches at 0 kW holds its meter there and would draw nothing). Its island goes dark
    from the next step, its switches open (the MPC's input refuses closed switches between
    dead blocks; the MPC itself keeps the battery off its floor, so the greedy runs here),
    its houses are unserved then, the trip is in the summary, and the run finishes."""
    bess1 = '  - name: BESS1\n    bus: "51r"\n    s_rated_kva: 24.5      # paper, Table I\n' \
            '    e_max_kwh: 100         # 4-hour battery at rated power (paper leaves it open)\n'
    scenario = variant([(bess1 + "    soc_initial: 0.9\n", bess1 + "    soc_initial: 0.10005\n"),
                        ("gei_penetration_pct: 100", "gei_penetration_pct: 0")], "gfm_trip")
    for controller, domain in (("greedy", 135),):
        out = run(scenario, domain, "--controller", controller)
        s = json.loads((out / "summary.json").read_text())
        trips = s.get("gfm_trips") or []
        check([t["gfm"] for t in trips] == ["BESS1"], f"{controller}: expected BESS1 to trip once, got {trips}")
        k = trips[0]["step"]
        g1 = [r for r in rows(out, "blocks.csv") if r["block"] == "G1"]
        check(g1 and all(r["energized"] == "0" for r in g1 if int(r["step"]) > k),
              f"{controller}: G1 still energized after BESS1 tripped")
        # BESS1 feeds B4 through S5: dark, S5 opens (and may close again later, from elsewhere).
        check("S5" in trips[0].get("switches_opened", []), f"{controller}: S5 not opened by the trip: {trips}")
        s5 = [r for r in rows(out, "switches.csv") if r["switch"] == "S5" and int(r["step"]) == k + 1]
        check(s5 and s5[0]["closed"] == "0", f"{controller}: S5 closed at step {k + 1}, after the trip: {s5}")
        # The next step, its houses are dark (later B4 may be fed from BESS2's island).
        after = [r for r in rows(out, "houses.csv") if int(r["step"]) == k + 1 and r["house"] in ("38", "50")]
        check(len(after) == 2 and all(r["served"] == "0" for r in after),
              f"{controller}: a house of BESS1's island was served after the trip")
        gfm = [r for r in rows(out, "gfm.csv") if r["gfm"] == "BESS2"]
        check(all(float(r["f_hz"]) > 59.0 for r in gfm), f"{controller}: BESS2's island lost its frequency")
        check(len({int(r["step"]) for r in rows(out, "GridState.csv")}) == s["steps"], f"{controller}: a step is missing")
        print(f"PASS gfm_trip with {controller} (BESS1 tripped at step {k}; its island dark after, S5 open, BESS2 untouched)")


def test_bad_scenario_exit_code():
    """A malformed or inconsistent scenario: exit code 2 and a message naming file and field."""
    bad = variant([("horizon: 12", "horizon: 99")], "bad")
    for exe, args in (("grid_sim", ["run", "--scenario", str(bad)]),
                      ("utility_controller", ["run", "--scenario", str(bad)]),
                      ("gei_agent", ["run", "--scenario", str(bad), "--house", "38"])):
        p = subprocess.run([str(ROOT / "build/bin" / exe), *args], capture_output=True, text=True, timeout=60)
        check(p.returncode == 2, f"{exe}: exit code {p.returncode}, expected 2")
        check(str(bad) in p.stderr and "scenario.horizon" in p.stderr and "expected" in p.stderr,
              f"{exe}: message must name file, field and expectation: {p.stderr!r}")
    p = subprocess.run([str(ROOT / "build/bin/gei_agent"), "run", "--scenario", str(FIVE), "--house", "7"],
                       capture_output=True, text=True, timeout=60)
    check(p.returncode == 2 and "--house 7" in p.stderr, f"unknown house: {p.returncode} {p.stderr!r}")
    p = subprocess.run([str(ROOT / "build/bin/grid_sim"), "run", "--domain", "999", "--scenario", str(FIVE)],
                       capture_output=True, text=True, timeout=60)
    check(p.returncode == 2, f"bad --domain: exit code {p.returncode}")
    print("PASS bad scenario exit code")


TESTS = {f.__name__[5:]: f for f in (test_lockstep_sequence, test_deterministic, test_house_never_starts, test_mpc_repair, test_gfm_trip,
                                     test_house_dies_mid_run, test_house_joins_again, test_bad_scenario_exit_code)}

if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in TESTS:
        print("usage: integration.py " + "|".join(TESTS))
        sys.exit(2)
    os.chdir(ROOT)
    TESTS[sys.argv[1]]()
