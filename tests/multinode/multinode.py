#!/usr/bin/env python3
"""Multi-node runs: every node its own network namespace (launch_scripts/multinode.sh).

Usage: multinode.py TEST (see TESTS below). Needs root and network namespaces; without
them a test reports itself skipped (exit 77) with the reason. As root with namespaces
available, every test runs.
"""
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests/integration"))
from integration import FIVE, HOUSES, check, check_lockstep_sequence, check_same_results, fail, rows, run, scratch, variant  # noqa: E402

MULTINODE = ROOT / "launch_scripts/multinode.sh"
DEFAULT = ROOT / "data/scenarios/ieee123_blackstart.yaml"
SKIP = 77


def skip_unless_namespaces():
    if os.geteuid() != 0:
        print("SKIP: multi-node runs need root (network namespaces)")
        sys.exit(SKIP)
    probe = f"geiprobe{os.getpid()}"
    p = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
    if p.returncode != 0:
        print(f"SKIP: network namespaces are not available here: {p.stderr.strip()}")
        sys.exit(SKIP)
    subprocess.run(["ip", "netns", "del", probe], check=True)


def namespaces():
    p = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True, check=True)
    return {line.split()[0] for line in p.stdout.splitlines() if line.strip()}


def multinode(scenario, nodes, *extra, expect_rc=0, out=None):
    out = out or scratch("gei_mn_")
    cmd = [str(MULTINODE), str(scenario), "--nodes", str(nodes), "--out", str(out), *extra]
    print("$", " ".join(cmd), flush=True)
    before = namespaces()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=1500)
    print(p.stdout)
    check(p.returncode == expect_rc, f"multinode.sh exit code {p.returncode}, expected {expect_rc}")
    left = namespaces() - before
    check(not left, f"namespaces left behind: {sorted(left)}")
    return out


def node_map(out):
    return {int(r["house"]): int(r["node"]) for r in rows(out, "node_map.csv")}


def test_small():
    """Five houses over 3 nodes for 4 steps: the message sequence, and the single host's files."""
    skip_unless_namespaces()
    m = multinode(FIVE, 3)
    check_lockstep_sequence(m)
    where = node_map(m)
    check(sorted(where) == HOUSES and set(where.values()) == {1, 2}, f"houses spread over nodes 1-2: {where}")
    # A house's private log is written on its own node, and nowhere else.
    for h, k in where.items():
        check((m / f"nodes/{k}/houses/house_{h}/log.csv").is_file(), f"house {h}'s private log on node {k}")
        for other in (0, 1, 2):
            if other != k:
                check(not (m / f"nodes/{other}/houses/house_{h}/log.csv").exists(), f"house {h}'s log also on node {other}")
    check(not (m / "houses").exists(), "no house data in node 0's folder")
    # Every node spoke over its own link.
    links = {int(r["node"]): int(r["sent_packets"]) for r in rows(m, "logs/links.csv")}
    check(sorted(links) == [0, 1, 2] and all(n > 0 for n in links.values()), f"packets sent per node link: {links}")
    single = run(FIVE, 141)
    files = check_same_results(single, m)
    print(f"PASS multinode small ({len(files)} CSV files and summary.json as on one host)")


def test_small_secure():
    """Five houses over 3 nodes with DDS Security: the single host's files; keys on their nodes."""
    skip_unless_namespaces()
    m = multinode(FIVE, 3, "--secure")
    check_lockstep_sequence(m)
    for h, k in node_map(m).items():
        check((m / f"nodes/{k}/security/house_{h}/key.pem").is_file(), f"house {h}'s key on node {k}")
        for other in (1, 2):
            if other != k:
                check(not (m / f"nodes/{other}/security/house_{h}").exists(), f"house {h}'s key also on node {other}")
    files = check_same_results(run(FIVE, 142), m)
    print(f"PASS multinode small secure ({len(files)} CSV files and summary.json as on one host)")


def test_node_map_and_bad_input():
    """A node map places houses; bad options and maps are refused with exit 2."""
    skip_unless_namespaces()
    bad = [(["--nodes", "1"], "--nodes expects"), (["--nodes", "3", "--cut-node", "7", "--cut-at-step", "1"], "--cut-node expects"),
           (["--nodes", "3", "--bogus"], "unknown option"), (["--nodes", "3", "--loss-node", "1", "--loss-pct", "0"], "--loss-pct expects"),
           (["--nodes", "3", "--kill", "discovery", "--kill-at-step", "1"], "--kill expects house_<id>, utility or grid_sim"),
           (["--nodes", "3", "--kill", "utility", "--kill-at-step", "x"], "--kill-at-step K")]
    for extra, words in bad:
        p = subprocess.run([str(MULTINODE), str(FIVE), "--out", str(scratch("gei_mn_")), *extra],
                           capture_output=True, text=True, timeout=60)
        check(p.returncode == 2 and words in p.stderr, f"{extra}: exit {p.returncode}, stderr {p.stderr!r}")
    mp = scratch("gei_mn_") / "map.txt"
    mp.write_text("38 5\n")
    p = subprocess.run([str(MULTINODE), str(FIVE), "--nodes", "3", "--node-map", str(mp), "--out", str(scratch("gei_mn_"))],
                       capture_output=True, text=True, timeout=60)
    check(p.returncode == 2 and "line 1" in p.stderr, f"node 5 of 3 refused: {p.returncode} {p.stderr!r}")
    mp.write_text("# house node\n38 2\n50 2\n59 2\n90 2\n99 1\n")
    m = multinode(FIVE, 3, "--node-map", str(mp))
    check(node_map(m) == {38: 2, 50: 2, 59: 2, 90: 2, 99: 1}, f"node map followed: {node_map(m)}")
    print("PASS multinode node map and bad input")


def test_cut_link():
    """Node 2's link down for two steps: its houses are absent for exactly those steps, then back."""
    skip_unless_namespaces()
    # 4 s a step: the link is back 4 s before step 3. The cut (~11 s) outlasts the
    # participants' 10 s lease, so the Discovery Server and the hubs have dropped the cut
    # houses, which join again with a new participant as soon as they hear they were counted
    # absent (HouseLoop::rejoinAfterSilence), in time for step 3.
    sc = variant([("end: \"10:00\"", "end: \"10:30\""), ("pacing_s: 0", "pacing_s: 4"),
                  ("phase_deadline_s: 10", "phase_deadline_s: 3")], "cut")
    m = multinode(sc, 3, "--cut-node", "2", "--cut-at-step", "1", "--cut-steps", "2", "--controller", "greedy")
    cut = {h for h, k in node_map(m).items() if k == 2}
    s = json.loads((m / "summary.json").read_text())
    absent = {a["house"]: a for a in s["absent_houses"]}
    check(cut and set(absent) == cut, f"node 2's houses {sorted(cut)} and only they absent: {sorted(absent)}")
    for h in cut:
        a = [x for x in s["absent_houses"] if x["house"] == h]
        check(len(a) == 1 and a[0]["since_step"] == 1 and a[0]["until_step"] == 2,
              f"house {h} absent for exactly steps 1-2: {a}")
    log = (m / "logs/grid_sim.log").read_text()
    check(all(f"house_{h} missing at the deadline" in log for h in cut), "grid_sim names each missed house")
    check(all(f"house {h} is back" in log for h in cut), "and each one's return")
    for h in cut:
        hlog = (m / f"nodes/2/logs/house_{h}.log").read_text()
        check("more than the participant's lease" in hlog and "joining the bus again with a new participant" in hlog,
              f"house {h} joined again with a new participant after the cut")
    faults = (m / "logs/faults.log").read_text()
    check("link down at step 1" in faults and "link up at step 3" in faults, f"faults log: {faults!r}")
    meter = rows(m, "MeterReading.csv")
    for h in cut:
        steps = sorted(int(x["step"]) for x in meter if x["house_id"] == str(h))
        check(steps == [0, 3, 4, 5], f"house {h}'s readings at steps {steps}, expected 0 and 3-5")
    print(f"PASS multinode cut link (houses {sorted(cut)} away for steps 1-2, back from step 3)")


def test_kill_and_restart():
    """A house, the utility and grid_sim each killed in a later step and restarted on their
    own nodes (house_59 before its range at step 1, the utility before its plan at step 2,
    grid_sim once step 3's plan clock is out): the fault-free multi-node run's files."""
    skip_unless_namespaces()
    sys.path.insert(0, str(ROOT / "tests/restart"))
    from restart import PACED, restarts, same_apart_from_restarts  # noqa: E402
    sc = variant(PACED, "mn_restarts")
    clean = multinode(sc, 3, "--controller", "greedy")
    m = multinode(sc, 3, "--controller", "greedy",
                  "--kill", "house_59", "--kill-at-step", "1", "--restart-after", "0.5",
                  "--kill", "utility", "--kill-at-step", "2", "--restart-after", "1",
                  "--kill", "grid_sim", "--kill-at-step", "3", "--kill-phase", "plan", "--restart-after", "1")
    who = sorted(r["who"] for r in restarts(m))
    check(who == ["grid_sim", "house_59", "utility"], f"three restarts recorded: {restarts(m)}")
    log = (m / "logs/restarts.log").read_text()
    check(all(f"{w} restarted (1)" in log for w in who), f"restarts.log names each: {log!r}")
    k = node_map(m)[59]
    check("resumed from" in (m / f"nodes/{k}/logs/house_59.log").read_text(), f"house 59 resumed on its node {k}")
    files = same_apart_from_restarts(clean, m)
    print(f"PASS multinode kill and restart ({len(files)} CSV files and summary.json as without the crashes)")


def test_interrupted():
    """Ctrl-C mid-run removes every namespace and process; the next run works."""
    skip_unless_namespaces()
    sc = variant([("pacing_s: 0", "pacing_s: 2")], "interrupted")
    out = scratch("gei_mn_")
    before = namespaces()
    p = subprocess.Popen([str(MULTINODE), str(sc), "--nodes", "3", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 120
    log = out / "logs/grid_sim.log"
    while time.time() < deadline and not (log.exists() and "] step 1/" in log.read_text()):
        time.sleep(0.5)
    check(log.exists() and "] step 1/" in log.read_text(), "the run reached step 1")
    check(len(namespaces() - before) == 4, f"4 namespaces while running: {sorted(namespaces() - before)}")
    p.send_signal(signal.SIGINT)
    text, _ = p.communicate(timeout=60)
    print(text)
    check(p.returncode == 130, f"exit code {p.returncode} after Ctrl-C, expected 130")
    check(namespaces() == before, f"namespaces left: {sorted(namespaces() - before)}")
    ps = subprocess.run(["ps", "-eo", "args"], capture_output=True, text=True).stdout
    check(str(out) not in ps, "a process of the interrupted run is still alive")
    check_lockstep_sequence(multinode(FIVE, 3))
    print("PASS multinode interrupted, then a clean run")


def default_run():
    return pathlib.Path(os.environ["GEI_MULTINODE_OUT"]) if "GEI_MULTINODE_OUT" in os.environ else None


def test_default():
    """The default scenario over 4 nodes, secured: it runs to the end with the houses spread
    over nodes 1-3 (its narrative and its security are checked by the next two tests)."""
    skip_unless_namespaces()
    out = default_run()
    if out is not None and out.exists():
        shutil.rmtree(out)
    m = multinode(DEFAULT, 4, "--secure", out=out)
    counts = {}
    for k in node_map(m).values():
        counts[k] = counts.get(k, 0) + 1
    check(sorted(counts) == [1, 2, 3], f"houses on nodes 1-3: {counts}")
    absent = json.loads((m / "summary.json").read_text())["absent_houses"]
    check(absent == [], f"houses absent: {absent}")
    print(f"PASS multinode default (houses per node {counts})")


def test_default_narrative():
    """The paper's narrative holds on the 4-node secured default run."""
    skip_unless_namespaces()
    m = default_run()
    check(m is not None and (m / "summary.json").is_file(), f"no recorded multinode default run in {m}")
    p = subprocess.run([sys.executable, str(ROOT / "tests/e2e/check_paper_narrative.py"), str(m)], text=True)
    check(p.returncode == 0, "the paper's narrative checks fail on the 4-node secured run")
    print("PASS multinode default narrative")


def test_default_secured():
    """Every process of the 4-node default run was secured under its own identity, and each
    house's key and private log stayed on its node."""
    skip_unless_namespaces()
    m = default_run()
    check(m is not None and (m / "summary.json").is_file(), f"no recorded multinode default run in {m}")
    where = node_map(m)
    logs = {"grid_sim": m / "logs/grid_sim.log", "utility": m / "logs/utility.log"}
    logs.update({f"house_{h}": m / f"nodes/{k}/logs/house_{h}.log" for h, k in where.items()})
    for name, log in logs.items():
        text = log.read_text() if log.is_file() else ""
        check(f"DDS Security as '{name}'" in text, f"{log} does not say it ran secured as '{name}'")
    for h, k in where.items():
        check((m / f"nodes/{k}/security/house_{h}/key.pem").is_file(), f"house {h}'s key on node {k}")
        check((m / f"nodes/{k}/houses/house_{h}/log.csv").is_file(), f"house {h}'s private log on node {k}")
        for other in (1, 2, 3):
            if other != k:
                check(not (m / f"nodes/{other}/security/house_{h}").exists(), f"house {h}'s key also on node {other}")
                check(not (m / f"nodes/{other}/houses/house_{h}/log.csv").exists(), f"house {h}'s log also on node {other}")
    print(f"PASS multinode default secured ({len(logs)} processes under their own identities)")


TESTS = {f.__name__[5:]: f for f in (test_small, test_small_secure, test_node_map_and_bad_input, test_cut_link, test_kill_and_restart,
                                     test_interrupted,
                                     test_default, test_default_narrative, test_default_secured)}

if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in TESTS:
        fail(f"usage: multinode.py {{{'|'.join(TESTS)}}}")
    TESTS[sys.argv[1]]()
