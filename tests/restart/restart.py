#!/usr/bin/env python3
"""A house that crashes and comes back (issue: any process can crash and come back).

Usage: restart.py TEST. Each test runs the five-house scenario for 6 steps, paced so that
a kill lands in a known step, over real DDS on its own domain ids (129, 130, 133, 147-179).
"""
import json
import pathlib
import shutil
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests/integration"))
from integration import WALL_FIELDS, check, check_same_results, fail, rows, run, scratch, variant  # noqa: E402

# 1.5 s a step, a 6 s barrier deadline: a house restarted after 0.5 s is back in time (it takes
# 2-3 s to read its checkpoint and rediscover grid_sim on a loaded machine), one restarted
# after 10 s is not.
PACED = [("end: \"10:00\"", "end: \"10:30\""), ("pacing_s: 0", "pacing_s: 1.5"), ("phase_deadline_s: 10", "phase_deadline_s: 6")]
HOUSE = 59


def summary(r):
    return json.loads((r / "summary.json").read_text())


def same_apart_from_restarts(a, b):
    """The two runs' CSVs and summaries are equal apart from wall-clock fields (the MPC's solve
    times among them) and the restart records."""
    for r in (a, b):
        s = summary(r)
        s.pop("restarts", None)
        for key in ("median_s", "max_s"):  # the MPC's solve times: wall clock
            s.get("mpc", {}).pop(key, None)
        (r / "summary.json").write_text(json.dumps(s, indent=2))
    return check_same_results(a, b)


def private_log(r, house=HOUSE):
    """The house's private log without its wall-clock column."""
    lines = (r / f"houses/house_{house}/log.csv").read_text().splitlines()
    head = lines[0].split(",")
    drop = head.index("solve_ms") if "solve_ms" in head else None
    return [",".join(v for i, v in enumerate(line.split(",")) if i != drop) for line in lines]


def readings(r, house=HOUSE):
    return sorted(int(m["step"]) for m in rows(r, "MeterReading.csv") if m["house_id"] == str(house))


def check_rows_unique(r):
    """No recorder row twice: one per topic, step and key."""
    for name, keys in (("MeterReading.csv", ["house_id"]), ("FlexibilityRange.csv", ["house_id", "interval"]),
                       ("MeterStatus.csv", ["house_id"]), ("DispatchSignal.csv", ["house_id", "interval"])):
        seen = [(m["step"], *(m[k] for k in keys)) for m in rows(r, name)]
        check(len(seen) == len(set(seen)), f"{name} holds a row twice")


def restarts(r):
    return summary(r)["restarts"]


def test_absent_reference():
    """--absent-house: the house misses exactly steps 1-2, is served again after, lives only its own steps."""
    sc = variant(PACED, "absent")
    r = run(sc, 150, "--absent-house", str(HOUSE), "--absent-steps", "1-2")
    s = summary(r)
    a = s["absent_houses"]
    check(len(a) == 1 and a[0]["house"] == HOUSE and a[0]["since_step"] == 1 and a[0]["until_step"] == 2 and a[0]["steps"] == 2,
          f"one absence of house {HOUSE} over steps 1-2: {a}")
    check(readings(r) == [0, 3, 4, 5], f"house {HOUSE}'s readings at steps {readings(r)}, expected 0, 3, 4, 5")
    ranges = sorted({int(x["step"]) for x in rows(r, "FlexibilityRange.csv") if x["house_id"] == str(HOUSE)})
    check(ranges == [0, 3, 4, 5], f"its ranges at steps {ranges}")
    log = private_log(r)
    check(len(log) == 1 + 4, f"its private log holds the 4 steps it lived: {len(log) - 1} rows")
    served = [int(st["energized"]) for st in rows(r, "MeterStatus.csv") if st["house_id"] == str(HOUSE)]
    check(served[-1] == 1, f"served again after its absence: energized per step {served}")
    check(restarts(r) == [], f"no restart recorded: {restarts(r)}")
    check_rows_unique(r)
    print(f"PASS absent reference (house {HOUSE} away for steps 1-2, energized per step {served})")


def test_seamless_restart():
    """Killed before its range at step 1 and back within the deadline: the fault-free run's files."""
    sc = variant(PACED, "seamless")
    clean = run(sc, 151)
    r = run(sc, 152, "--kill", f"house_{HOUSE}", "--kill-at-step", "1", "--restart-after", "0.5")
    rs = restarts(r)
    check(len(rs) == 1 and rs[0]["who"] == f"house_{HOUSE}" and "checkpoint after step 0" in rs[0]["said"],
          f"one restart of house {HOUSE}, from its checkpoint after step 0: {rs}")
    check(summary(r)["absent_houses"] == [], f"never absent: {summary(r)['absent_houses']}")
    check("restarted (1)" in (r / "logs/restarts.log").read_text(), "restarts.log names it")
    check(private_log(r) == private_log(clean), "its private log equals the fault-free run's (solve times apart)")
    check_rows_unique(r)
    files = same_apart_from_restarts(clean, r)
    print(f"PASS seamless restart ({len(files)} CSV files and summary.json as without the crash)")


def test_restart_after_absence():
    """Back after the deadline: absent for some steps, then the reference absence's files exactly."""
    sc = variant(PACED, "late")
    r = run(sc, 153, "--kill", f"house_{HOUSE}", "--kill-at-step", "1", "--restart-after", "10")
    a = summary(r)["absent_houses"]
    check(len(a) == 1 and a[0]["since_step"] == 1 and a[0]["until_step"] is not None and a[0]["until_step"] < 5,
          f"one absence from step 1 that ends before the last step: {a}")
    until = a[0]["until_step"]
    check(readings(r) == [0] + list(range(until + 1, 6)), f"readings at {readings(r)}")
    ref = run(sc, 154, "--absent-house", str(HOUSE), "--absent-steps", f"1-{until}")
    check(private_log(r) == private_log(ref), "its private log equals the reference absence's")
    check_rows_unique(r)
    files = same_apart_from_restarts(ref, r)
    print(f"PASS restart after absence (away for steps 1-{until}; {len(files)} CSV files as the reference absence)")


def test_restart_in_operation():
    """Killed after its range, before its operation, back within the deadline: the fault-free files."""
    sc = variant(PACED, "operation")
    clean = run(sc, 155)
    r = run(sc, 156, "--kill", f"house_{HOUSE}", "--kill-at-step", "2", "--kill-phase", "operation", "--restart-after", "0.5")
    print((r / f"logs/house_{HOUSE}.log").read_text())  # what the resumed house waited for, if a check fails
    check(len(restarts(r)) == 1 and "checkpoint after step 1" in restarts(r)[0]["said"], f"restart record: {restarts(r)}")
    check(private_log(r) == private_log(clean), "its private log equals the fault-free run's")
    check_rows_unique(r)
    files = same_apart_from_restarts(clean, r)
    print(f"PASS restart in operation ({len(files)} CSV files as without the crash)")


def test_restart_in_plan():
    """Killed once its range at step 2 is sent, so that it is away while the utility plans and
    dispatches it, and back 0.5 s later: it reads its dispatch from what DDS kept, operates the
    step once, and the run's files are the fault-free run's."""
    sc = variant(PACED, "plan")
    clean = run(sc, 133)
    r = run(sc, 130, "--kill", f"house_{HOUSE}", "--kill-at-step", "2", "--kill-phase", "plan", "--restart-after", "0.5")
    log = (r / f"logs/house_{HOUSE}.log").read_text()
    print(log)  # what the resumed house waited for, if a check fails
    check("killing itself before its dispatch (its range sent)" in log, "the house killed itself once its range was sent")
    check(len(restarts(r)) == 1 and "checkpoint after step 1" in restarts(r)[0]["said"], f"restart record: {restarts(r)}")
    check(summary(r)["absent_houses"] == [], f"never absent: {summary(r)['absent_houses']}")
    check(private_log(r) == private_log(clean), "its private log equals the fault-free run's")
    check_rows_unique(r)
    files = same_apart_from_restarts(clean, r)
    print(f"PASS restart in plan ({len(files)} CSV files as without the crash)")


def test_restart_without_checkpoint():
    """A house restarted without its checkpoint says so and is recorded as new; the run goes on."""
    sc = variant(PACED, "nocheckpoint")
    out = scratch("gei_run_")
    # Its checkpoint cannot be written (a folder stands where the file goes): it starts over.
    (out / f"houses/house_{HOUSE}").mkdir(mode=0o700, parents=True)
    (out / f"houses/house_{HOUSE}/state").mkdir()
    p = subprocess.run([str(ROOT / "launch_scripts/run_scenario.sh"), str(sc), "--out", str(out), "--domain", "157",
                        "--kill", f"house_{HOUSE}", "--kill-at-step", "2", "--restart-after", "0.5"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    print(p.stdout)
    check(p.returncode == 0, f"exit code {p.returncode}")
    rs = restarts(out)
    check(len(rs) == 1 and "a new house" in rs[0]["said"], f"the restart is recorded as a new house: {rs}")
    log = (out / f"logs/house_{HOUSE}.log").read_text()
    check("checkpoint was not saved" in log and "starting as a new house" in log, "its log says why")
    check(readings(out) == list(range(6)), f"it went on: readings at {readings(out)}")
    print("PASS restart without checkpoint (recorded as a new house)")


def test_checkpoint_of_another_run():
    """Checkpoints left in the folder by an earlier run are not taken up by a new one."""
    sc = variant(PACED, "another")
    first = run(sc, 158)
    again = scratch("gei_run_again_")
    again.rmdir()
    shutil.copytree(first, again)
    for f in list(again.glob("*.csv")) + [again / "summary.json"]:
        f.unlink()
    p = subprocess.run([str(ROOT / "launch_scripts/run_scenario.sh"), str(sc), "--out", str(again), "--domain", "159"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    check(p.returncode == 0, f"exit code {p.returncode}: {p.stdout}")
    check("belongs to another run" in (again / f"logs/house_{HOUSE}.log").read_text(), "the house says so")
    check(private_log(again) == private_log(first), "its private log starts over and equals the first run's")
    check_same_results(first, again)
    print("PASS checkpoint of another run (ignored; the same results as the first run)")


def test_restart_failed():
    """--restart-failed restarts a house that died (no --restart-after), and logs it."""
    sc = variant(PACED, "failed")
    clean = run(sc, 160)
    r = run(sc, 161, "--kill", f"house_{HOUSE}", "--kill-at-step", "3", "--restart-failed", "2")
    check(len(restarts(r)) == 1, f"one restart: {restarts(r)}")
    check("exited with code" in (r / "logs/restarts.log").read_text(), "restarts.log says why")
    check(readings(r)[-1] == 5, f"it lived to the end: readings at {readings(r)}")
    a = summary(r)["absent_houses"]
    if a:  # back within the deadline: no absence; else one that ended
        check(len(a) == 1 and a[0]["until_step"] is not None, f"an absence that ended: {a}")
    else:
        same_apart_from_restarts(clean, r)
    print(f"PASS restart failed (absences {a})")


def utility_restart(controller, domains, phase="plan"):
    """Killed at step 2 in `phase`: before planning it or on the ranges clock it resumes
    after step 1; on the operation clock, after step 2 (it had planned it)."""
    sc = variant(PACED, f"utility_{controller}_{phase}")
    clean = run(sc, domains[0], "--controller", controller)
    r = run(sc, domains[1], "--controller", controller, "--kill", "utility", "--kill-at-step", "2",
            "--kill-phase", phase, "--restart-after", "1")
    after = 2 if phase == "operation" else 1
    rs = restarts(r)
    check(len(rs) == 1 and rs[0]["who"] == "utility" and f"checkpoint after step {after}" in rs[0]["said"],
          f"one restart of the utility, from its checkpoint after step {after}: {rs}")
    log = (r / "logs/utility.log").read_text()
    check("resumed from" in log and f"after step {after}" in log, "the utility's log says it resumed")
    check_rows_unique(r)
    plans = sorted(int(p["step"]) for p in rows(r, "ControlPlan.csv"))
    check(len(set(plans)) == 6, f"a plan for every step: {plans}")
    files = same_apart_from_restarts(clean, r)
    return files


def test_utility_restart_greedy():
    """The utility killed before its plan at step 2 and restarted: the fault-free run's files."""
    files = utility_restart("greedy", (162, 163))
    print(f"PASS utility restart, greedy ({len(files)} CSV files as without the crash)")


def test_utility_restart_mpc():
    """The same with the MPC: its previous plan comes back from the checkpoint, so do its plans."""
    files = utility_restart("mpc", (164, 165))
    print(f"PASS utility restart, mpc ({len(files)} CSV files as without the crash)")


def test_utility_restart_ranges():
    """The utility killed on step 2's ranges clock (greedy): the fault-free run's files."""
    files = utility_restart("greedy", (178, 179), "ranges")
    print(f"PASS utility restart in ranges ({len(files)} CSV files as without the crash)")


def test_utility_restart_operation():
    """The utility killed on step 2's operation clock, its plan sent (MPC): the fault-free files."""
    files = utility_restart("mpc", (148, 149), "operation")
    print(f"PASS utility restart in operation ({len(files)} CSV files as without the crash)")


def test_utility_back_after_tg_return():
    """The TG back at 09:30 (step 2); the utility (greedy) killed before its plan at step 1
    and restarted 4 s later, so that it misses plan deadlines (3 s) and is back only after
    the TG returned: while it is away grid_sim holds the switches, and once it is back it
    still synchronizes the feeder with the TG, within limits."""
    sc = variant([("returns_at: \"11:45\"", "returns_at: \"09:30\""), ("end: \"10:00\"", "end: \"11:30\""),
                  ("plan_deadline_s: 60", "plan_deadline_s: 3"), *PACED[1:]], "tg_return")
    r = run(sc, 129, "--controller", "greedy", "--kill", "utility", "--kill-at-step", "1", "--restart-after", "4")
    s = summary(r)
    rs = restarts(r)
    check(len(rs) == 1 and rs[0]["who"] == "utility", f"one restart of the utility: {rs}")
    check("step 1 phase 3: utility missing at the deadline" in (r / "logs/grid_sim.log").read_text(),
          "grid_sim's log names the utility missing at step 1's plan deadline")
    plans = sorted({int(p["step"]) for p in rows(r, "ControlPlan.csv")})
    back = min((k for k in plans if k > 0), default=None)
    check(back is not None and back >= 3 and plans == [0] + list(range(back, s["steps"])),
          f"plans at step 0 and from the utility's return (after the TG's, step 2) on, none between: {plans}")
    closed = {}
    for w in rows(r, "switches.csv"):
        closed.setdefault(int(w["step"]), {})[w["switch"]] = w["closed"]
    # switches.csv holds each step's state before its plan: step 0's plan shows at step 1.
    check(all(closed[k] == closed[1] for k in range(1, back + 1)),
          f"no switch moved while no plan came (steps 1-{back - 1})")
    tg_at = s["tg_synchronized_at"]
    back_time = f"{9 + back // 4:02d}:{15 * (back % 4):02d}"
    check(tg_at is not None and tg_at >= back_time, f"the TG synchronized ({tg_at}) once the utility was back ({back_time})")
    check(s["limit_violations"]["total"] == 0, f"no limit violated: {s['limit_violations']}")
    print(f"PASS utility back after the TG returned (plans again from step {back}, TG synchronized at {tg_at})")


def discovery_restart(phase, domains, *controller):
    """The Discovery Server killed in step 1's PHASE and back once its clients have dropped it
    (the launcher waits its 5 s lease and 2 s more), then house 59 killed at step 7, with the
    new server up, and back 0.5 s later: matched participants keep talking while the server
    is away, the new house participant is heard again at once, and the run's files are the
    fault-free run's apart from the restart record. (Restarted 1 s after its kill, the server
    was taken for the old one and grid_sim never heard the restarted house in 2 of 10 runs,
    Fast-DDS#2534: data/dds/discovery_server.xml.)"""
    sc = variant([("end: \"10:00\"", "end: \"11:30\""), *PACED[1:]], f"discovery_{phase}")
    clean = run(sc, domains[0], *controller)
    r = run(sc, domains[1], *controller, "--kill", "discovery", "--kill-at-step", "1", "--kill-phase", phase,
            "--restart-after", "1", "--kill", f"house_{HOUSE}", "--kill-at-step", "7", "--restart-after", "0.5")
    log = (r / "logs/restarts.log").read_text()
    check(f"discovery server killed at step 1 in its {phase} phase" in log and "discovery server restarted (1) after 7 s" in log,
          f"restarts.log: the server killed in step 1's {phase} phase, and back after 7 s: {log!r}")
    check(log.index("discovery server restarted") < log.index(f"house_{HOUSE} restarted"),
          f"the house was restarted after the new server was up: {log!r}")
    rs = restarts(r)
    check(len(rs) == 1 and rs[0]["who"] == f"house_{HOUSE}" and "checkpoint after step 6" in rs[0]["said"],
          f"one restart of house {HOUSE}, from its checkpoint after step 6: {rs}")
    check(summary(r)["absent_houses"] == [], f"no house absent: {summary(r)['absent_houses']}")
    check_rows_unique(r)
    files = same_apart_from_restarts(clean, r)
    print(f"PASS discovery restart in its {phase} phase, then a house's ({len(files)} CSV files as without the faults)")


def test_discovery_restart():
    discovery_restart("ranges", (166, 167))


def test_discovery_restart_plan():
    # The MPC's plan phase lasts long enough for the kill to land in it (greedy's: milliseconds).
    discovery_restart("plan", (168, 169), "--controller", "mpc")


def test_discovery_restart_operation():
    discovery_restart("operation", (157, 159))


def grid_sim_restart(phase, domains):
    sc = variant(PACED, f"grid_sim_{phase}")
    clean = run(sc, domains[0])
    r = run(sc, domains[1], "--kill", "grid_sim", "--kill-at-step", "2", "--kill-phase", phase, "--restart-after", "1")
    rs = restarts(r)
    check(len(rs) == 1 and rs[0]["who"] == "grid_sim" and rs[0]["said"] == "resumed after step 1",
          f"one restart of grid_sim, resumed after step 1: {rs}")
    check(summary(r)["absent_houses"] == [], f"no house absent: {summary(r)['absent_houses']}")
    check("killed at step 2" in (r / "logs/restarts.log").read_text(), "restarts.log names it")
    check_rows_unique(r)
    for h in (38, 50, 59, 90, 99):
        check(private_log(r, h) == private_log(clean, h), f"house {h} lived every step once: its private log as without the crash")
    files = same_apart_from_restarts(clean, r)
    print(f"PASS grid_sim restart in {phase} ({len(files)} CSV files and summary.json as without the crash)")


def test_grid_sim_restart_ranges():
    """grid_sim killed once step 2's range clock is out, resumed 1 s later: the fault-free files."""
    grid_sim_restart("ranges", (170, 171))


def test_grid_sim_restart_plan():
    """grid_sim killed once step 2's plan clock is out: the fault-free files."""
    grid_sim_restart("plan", (172, 173))


def test_grid_sim_restart_operation():
    """grid_sim killed once step 2's operation clock is out (the houses operate without it):
    the fault-free files, no step lived twice."""
    grid_sim_restart("operation", (174, 175))


def test_two_faults_at_once():
    """grid_sim and a house killed in the same step (grid_sim once step 2's range clock is out,
    the house before its range), the utility in the next: all back, the fault-free files."""
    sc = variant(PACED, "two_faults")
    clean = run(sc, 176)
    r = run(sc, 177, "--kill", "grid_sim", "--kill-at-step", "2", "--kill-phase", "ranges", "--restart-after", "1",
            "--kill", f"house_{HOUSE}", "--kill-at-step", "2", "--restart-after", "0.5",
            "--kill", "utility", "--kill-at-step", "3", "--restart-after", "1")
    print((r / f"logs/house_{HOUSE}.log").read_text())
    who = sorted(x["who"] for x in restarts(r))
    check(who == ["grid_sim", f"house_{HOUSE}", "utility"], f"three restarts recorded: {restarts(r)}")
    check(summary(r)["absent_houses"] == [], f"no house absent: {summary(r)['absent_houses']}")
    check_rows_unique(r)
    for h in (38, 50, 59, 90, 99):
        check(private_log(r, h) == private_log(clean, h), f"house {h} lived every step once: its private log as without the crash")
    files = same_apart_from_restarts(clean, r)
    print(f"PASS two faults at once, a third after ({len(files)} CSV files and summary.json as without the crashes)")


def test_bad_options():
    """Fault options with bad values are refused with exit 2 and a message naming them."""
    cases = [(["--kill", "bogus", "--kill-at-step", "1"], "--kill expects house_<id>, utility, grid_sim or discovery"),
             (["--kill", "grid_sim", "--kill-at-step", "1", "--kill-phase", "x"], "--kill-phase for grid_sim expects"),
             (["--kill", "discovery", "--kill-at-step", "1", "--secure"], "--kill discovery needs the Discovery Server"),
             (["--kill", "house_59"], "--kill-at-step"),
             (["--kill", "house_59", "--kill-at-step", "1", "--kill-phase", "compute"], "--kill-phase for a house expects"),
             (["--kill", "discovery", "--kill-at-step", "1", "--kill-phase", "x"], "--kill-phase for discovery expects"),
             (["--kill", "utility", "--kill-at-step", "1", "--kill-phase", "x"], "--kill-phase for the utility expects"),
             (["--restart-after", "3"], "--restart-after goes with --kill"),
             (["--absent-house", "59", "--absent-steps", "3"], "--absent-steps K-M")]
    for extra, words in cases:
        p = subprocess.run([str(ROOT / "launch_scripts/run_scenario.sh"), str(ROOT / "tests/data/scenarios/five_houses.yaml"),
                            "--out", "/tmp/gei_bad_restart", *extra], capture_output=True, text=True, timeout=60)
        check(p.returncode == 2 and words in p.stderr, f"{extra}: exit {p.returncode}, stderr {p.stderr!r}")
    # A domain whose Discovery Server port another server holds (another run on it): refused.
    port = 11811 + 147
    ds = subprocess.Popen(["fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", str(port)],
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(1.0)
        p = subprocess.run([str(ROOT / "launch_scripts/run_scenario.sh"), str(ROOT / "tests/data/scenarios/five_houses.yaml"),
                            "--out", str(scratch("gei_run_")), "--domain", "147"], capture_output=True, text=True, timeout=60)
        check(p.returncode == 2 and f"could not listen on 127.0.0.1:{port} (domain 147)" in p.stderr,
              f"a taken Discovery Server port: exit {p.returncode}, stderr {p.stderr!r}")
    finally:
        ds.terminate()
        ds.wait()
    agent = ROOT / "build/bin/gei_agent"
    for extra, words in ((["--absent-steps", "2-1"], "expected K-M"), (["--crash-at", "1:compute"], "K:operation or K:plan or K:ranges"),
                         (["--absent-steps", "3-9"], "the scenario has steps 0..3")):
        p = subprocess.run([str(agent), "run", "--scenario", str(ROOT / "tests/data/scenarios/five_houses.yaml"), "--house", "59",
                            "--domain", "169", *extra], capture_output=True, text=True, timeout=60)
        check(p.returncode == 2 and words in (p.stdout + p.stderr), f"gei_agent {extra}: exit {p.returncode}, {p.stdout + p.stderr!r}")
    print("PASS bad options")


TESTS = {name[5:]: f for name, f in globals().items() if name.startswith("test_")}

if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in TESTS:
        print(f"usage: restart.py {{{'|'.join(TESTS)}}}", file=sys.stderr)
        sys.exit(2)
    TESTS[sys.argv[1]]()
