#!/usr/bin/python3
"""The dashboard in a real browser: headless Chromium driven over its DevTools protocol
(dashboard/tools/cdp.py) beside the five-house scenario over real DDS.

Usage: dashboard_test.py TEST (see TESTS below). Chromium is required: without it a test
fails (setup.sh installs it), it is never skipped.
"""
import os
import pathlib
import re
import socket
import subprocess
import sys
import time
import urllib.request

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests/integration"))
sys.path.insert(0, str(ROOT / "dashboard/tools"))
from integration import FIVE, check, check_same_results, fail, rows, run, scratch, variant  # noqa: E402
from cdp import Browser, BrowserError  # noqa: E402

DASHBOARD = ROOT / "build/bin/dashboard"
# What the page shows, read from its DOM in one go.
PAGE = """(() => {
  const q = (s) => [...document.querySelectorAll(s)].map((e) => e.dataset.name).sort();
  return {
    version: Number(document.body.dataset.version || -1),
    step: Number(document.getElementById('step').dataset.step),
    step_text: document.getElementById('step').textContent,
    time: document.getElementById('time').textContent,
    islands: Number(document.getElementById('islands').dataset.islands),
    energized: q('#feeder .block[data-energized="1"]'),
    closed: q('#feeder .switch[data-closed="1"]'),
    served_houses: [...document.querySelectorAll('#feeder .house[data-served="1"]')].map((e) => Number(e.dataset.id)).sort((a, b) => a - b),
    houses_served: document.getElementById('houses-served').textContent,
    houses_gei: document.getElementById('houses-gei').textContent,
    restored: document.getElementById('restored-kwh').textContent,
    events: [...document.querySelectorAll('#events li')].map((e) => [Number(e.dataset.step), e.textContent]),
    event_kinds: [...document.querySelectorAll('#events li')].map((e) => e.dataset.kind),
    absent: document.getElementById('absent').textContent,
    refused: document.getElementById('refused').textContent,
    mode: document.getElementById('mode').textContent,
    phase: Number(document.getElementById('phase').dataset.phase),
    slider: document.getElementById('replay-bar').hidden ? null :
            {value: Number(document.getElementById('slider').value), max: Number(document.getElementById('slider').max)},
    solve: document.getElementById('solve-s').textContent,
  };
})()"""


def env_for(domain):
    """The environment of a process joining run_scenario.sh's DDS domain `domain`."""
    env = dict(os.environ)
    if os.environ.get("GEI_TEST_DISCOVERY", "server") == "server":
        env["GEI_DISCOVERY_SERVER"] = f"127.0.0.1:{11811 + domain}"
    return env


class Dashboard:
    """build/bin/dashboard on a free port, stopped by its PID."""

    def __init__(self, *args, env=None):
        check(DASHBOARD.exists(), f"{DASHBOARD} missing: build the dashboard target")
        self.log = open(scratch("gei_dashboard_") / "dashboard.log", "w+")
        self.proc = subprocess.Popen([str(DASHBOARD), *args, "--port", "0"], stdout=subprocess.PIPE,
                                     stderr=self.log, text=True, env=env)
        line = self.proc.stdout.readline()  # "dashboard: http://127.0.0.1:PORT/ (...)"
        m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        if not m:
            self.stop()
            fail(f"dashboard printed {line!r} instead of its URL; log:\n{open(self.log.name).read()}")
        self.port = int(m.group(1))
        self.url = f"http://127.0.0.1:{self.port}/"

    def get(self, path):
        with urllib.request.urlopen(self.url + path.lstrip("/"), timeout=5) as r:
            return r.read().decode()

    def usage(self):
        """CPU seconds used so far and resident memory (MiB), from /proc."""
        stat = pathlib.Path(f"/proc/{self.proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        cpu_s = (int(stat[11]) + int(stat[12])) / os.sysconf("SC_CLK_TCK")
        rss = next(l for l in pathlib.Path(f"/proc/{self.proc.pid}/status").read_text().splitlines() if l.startswith("VmRSS"))
        return cpu_s, int(rss.split()[1]) / 1024

    def stop(self):
        """SIGTERM by PID; its exit code (0 when it stopped cleanly)."""
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                fail("dashboard did not stop within 10 s of SIGTERM")
        return self.proc.returncode


def start_run(scenario, domain):
    out = scratch("gei_run_")
    cmd = [str(ROOT / "launch_scripts/run_scenario.sh"), str(scenario), "--out", str(out), "--domain", str(domain),
           "--discovery", os.environ.get("GEI_TEST_DISCOVERY", "server")]
    print("$", " ".join(cmd), flush=True)
    return out, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def recorded(out):
    """Per step, from the recorder's files: time, energized blocks, closed switches, islands."""
    steps = {}
    for b in rows(out, "blocks.csv"):
        s = steps.setdefault(int(b["step"]), {"time": b["time"], "energized": [], "closed": [], "islands": set()})
        if b["energized"] == "1":
            s["energized"].append(b["block"])
            s["islands"].add(b["island"])
    for w in rows(out, "switches.csv"):
        if w["closed"] == "1":
            steps[int(w["step"])]["closed"].append(w["switch"])
    for s in steps.values():
        s["energized"].sort()
        s["closed"].sort()
        s["islands"] = len(s["islands"])
    return steps


def check_page_matches(page, rec, where):
    k = page["step"]
    check(k in rec, f"{where}: the page shows step {k}, which the recorder has not ({sorted(rec)})")
    r = rec[k]
    check(page["time"] == r["time"], f"{where}: step {k} shown at {page['time']}, recorded at {r['time']}")
    check(str(k) in page["step_text"], f"{where}: step text {page['step_text']!r} does not say step {k}")
    check(page["energized"] == r["energized"],
          f"{where}: step {k} energized blocks on the page {page['energized']}, in blocks.csv {r['energized']}")
    check(page["closed"] == r["closed"],
          f"{where}: step {k} closed switches on the page {page['closed']}, in switches.csv {r['closed']}")
    check(page["islands"] == r["islands"], f"{where}: step {k} shows {page['islands']} islands, blocks.csv has {r['islands']}")


def open_page(browser, url):
    browser.open(url)
    if not browser.wait_for("Number(document.body.dataset.version || -1) >= 0", 15):
        fail(f"the page at {url} never showed a state")


def test_live():
    """Five houses paced 1.5 s a step with the dashboard: the page follows the run step by
    step, its blocks and switches those the recorder wrote; a page opened mid-run gets
    the whole run so far at once."""
    sc = variant([("pacing_s: 0", "pacing_s: 1.5")], "live")
    domain = 191
    dash = Dashboard("--scenario", str(sc), "--domain", str(domain), env=env_for(domain))
    try:
        with Browser() as b:
            open_page(b, dash.url)
            out, proc = start_run(sc, domain)
            samples, reloaded = [], None
            deadline = time.time() + 120
            while proc.poll() is None and time.time() < deadline:
                page = b.eval(PAGE)
                if page["step"] >= 0 and (not samples or samples[-1]["step"] != page["step"]):
                    samples.append(page)
                # Mid-run, a fresh page: it must show the current state, history included, at once.
                if reloaded is None and page["step"] >= 2:
                    before = page["step"]
                    t0 = time.time()
                    open_page(b, dash.url)
                    fresh = b.wait_for(f"(() => {{ const p = {PAGE}; return p.step >= {before} ? p : null; }})()", 5, 0.05)
                    check(fresh is not None, f"a page opened at step {before} did not show it within 5 s")
                    reloaded = (before, time.time() - t0, fresh)
                time.sleep(0.2)
            if proc.poll() is None:
                proc.kill()
                fail("the run did not finish within 120 s")
            print(proc.stdout.read())
            check(proc.returncode == 0, f"run_scenario exit code {proc.returncode}")
            final = b.wait_for(f"(() => {{ const p = {PAGE}; return p.step === 3 && p.phase === 0 ? p : null; }})()", 10)
            check(final is not None, f"after the run the page shows {b.eval(PAGE)}, expected step 3, run finished")
            # Nothing changes any more: a page opened now shows the run only if the server
            # sends the state on connecting.
            open_page(b, dash.url)
            after = b.wait_for(f"(() => {{ const p = {PAGE}; return p.step === 3 ? p : null; }})()", 5, 0.05)
            check(after is not None, f"a page opened after the run shows {b.eval(PAGE)}, expected step 3 at once")
        rec = recorded(out)
        for p in samples + [final, after] + ([reloaded[2]] if reloaded else []):
            check_page_matches(p, rec, "live page")
        shown = [p["step"] for p in samples]
        check(len(shown) >= 3 and shown == sorted(shown), f"the page showed steps {shown}; expected >= 3 steps in order")
        check(reloaded is not None, "the page never reached step 2 during the run")
        before, took, fresh = reloaded
        check(any(s == 0 and "switch S5 closed" in t for s, t in fresh["events"]),
              f"a page opened at step {before} lacks step 0's events: {fresh['events'][-3:]}")
        # Houses and energy: grid_sim's aggregates of the last step (GridEvents.csv).
        ev = rows(out, "GridEvents.csv")[-1]
        check(final["houses_served"] == ev["houses_served"] and final["houses_gei"] == ev["gei_houses_served"],
              f"houses served on the page {final['houses_served']} ({final['houses_gei']} GEI), GridEvents.csv "
              f"{ev['houses_served']} ({ev['gei_houses_served']} GEI)")
        check(abs(float(final["restored"]) - float(ev["restored_kwh"])) <= 0.05,
              f"restored energy on the page {final['restored']}, GridEvents.csv {ev['restored_kwh']}")
        served = sorted(int(h["house"]) for h in rows(out, "houses.csv") if h["step"] == "2" and h["served"] == "1")
        check(final["served_houses"] == served, f"houses drawn served at step 3 {final['served_houses']}, "
                                                f"served during step 2 in houses.csv {served}")
        print(f"page followed steps {shown}; a page opened at step {before} showed it after {took:.2f} s")
    finally:
        rc = dash.stop()
    check(rc == 0, f"dashboard exit code {rc} on SIGTERM")
    print("PASS dashboard live")


def test_same_results():
    """The same run with a dashboard (a browser on it, a viewer that never reads its stream,
    one that hangs up) and without one: identical recorded files."""
    sc = variant([("pacing_s: 0", "pacing_s: 0.3")], "same")
    domain = 192
    dash = Dashboard("--scenario", str(sc), "--domain", str(domain), env=env_for(domain))
    stalled = socket.create_connection(("127.0.0.1", dash.port))
    try:
        stalled.sendall(b"GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")  # and never read
        with socket.create_connection(("127.0.0.1", dash.port)) as gone:
            gone.sendall(b"GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        with Browser() as b:
            open_page(b, dash.url)
            cpu0, _ = dash.usage()
            t0 = time.time()
            with_dash = run(sc, domain)
            wall = time.time() - t0
            cpu1, rss = dash.usage()
            page = b.wait_for(f"(() => {{ const p = {PAGE}; return p.step === 3 && p.phase === 0 ? p : null; }})()", 10)
            check(page is not None, f"the page did not reach the run's end: {b.eval(PAGE)}")
        check(dash.proc.poll() is None, "the dashboard died during the run")
        state = dash.get("/state.json")
        check('"finished":true' in state, "the dashboard's state does not say the run finished")
        print(f"dashboard during the run: {cpu1 - cpu0:.2f} s CPU over {wall:.1f} s, {rss:.0f} MiB resident")
    finally:
        stalled.close()
        rc = dash.stop()
    check(rc == 0, f"dashboard exit code {rc} on SIGTERM")
    without = run(sc, domain + 1)
    files = check_same_results(with_dash, without)
    print(f"PASS dashboard same results ({len(files)} CSV files and summary.json identical)")


def test_replay():
    """A finished run (house 90 never started) served from its folder: the page opens at
    the last step, and the slider shows each step as the recorder wrote it, the absent
    house among the events."""
    sc = variant([("startup_deadline_s: 15", "startup_deadline_s: 4")], "replay")
    out = run(sc, 138, "--skip-house", "90")
    rec = recorded(out)
    dash = Dashboard("--replay", str(out), "--scenario", str(sc))
    try:
        with Browser() as b:
            open_page(b, dash.url)
            page = b.eval(PAGE)
            check(page["slider"] == {"value": 3, "max": 3}, f"replay slider {page['slider']}, expected at the last step 3")
            check(page["mode"] == "REPLAY", f"mode shown {page['mode']!r}")
            check(page["solve"] == "not recorded", f"solve time shown {page['solve']!r}: the CSVs do not record it")
            check_page_matches(page, rec, "replay at its opening")
            for k in (0, 1, 2, 3):
                b.eval(f"(() => {{ const s = document.getElementById('slider'); s.value = '{k}';"
                       " s.dispatchEvent(new Event('input')); })()")
                page = b.wait_for(f"(() => {{ const p = {PAGE}; return p.step === {k} ? p : null; }})()", 5)
                check(page is not None, f"the slider at {k} did not show step {k}")
                check_page_matches(page, rec, f"replay slider at {k}")
                later = [s for s, _ in page["events"] if s > k]
                check(not later, f"slider at {k}: events of later steps {later} listed")
            ev = rows(out, "GridEvents.csv")
            merged = [e["step"] for e in ev if "islands merged" in e["events"]]
            check(all(any(str(s) == m and "islands merged" in t for s, t in page["events"]) for m in merged),
                  f"the merge of the islands at step(s) {merged} is not listed: {page['events']}")
            absent = [(s, t) for (s, t), kind in zip(page["events"], page["event_kinds"]) if kind == "absent"]
            check(any(s == 0 and "house 90 absent" in t for s, t in absent), f"no 'house 90 absent' event: {page['events']}")
            check(merged, "GridEvents.csv has no merge of the islands: the scenario changed?")
            refused = [t for (_, t), kind in zip(page["events"], page["event_kinds"]) if kind == "refused"]
            check(len(refused) == int(ev[-1]["refused_commands"]),
                  f"{len(refused)} refused commands listed, GridEvents.csv counts {ev[-1]['refused_commands']}")
            check(page["absent"] == "1" and page["refused"] == ev[-1]["refused_commands"],
                  f"absent / refused shown {page['absent']} / {page['refused']}, expected 1 / {ev[-1]['refused_commands']}")
    finally:
        rc = dash.stop()
    check(rc == 0, f"dashboard exit code {rc} on SIGTERM")
    print("PASS dashboard replay")


def test_secure():
    """A secured run (DDS Security, unicast discovery) with the dashboard as the read-only
    observer identity: it sees the run's steps as recorded."""
    import json
    sc = variant([("pacing_s: 0", "pacing_s: 1")], "secure")
    domain = 97  # unicast ports below the ephemeral range
    sec = scratch("gei_dash_sec_") / "security"
    p = subprocess.run([str(ROOT / "launch_scripts/make_security.sh"), str(sc), str(sec)], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=120)
    check(p.returncode == 0, f"make_security.sh failed:\n{p.stdout}")
    env = {k: v for k, v in os.environ.items() if k != "GEI_DISCOVERY_SERVER"}
    # As demo.sh --live --secure: announced to the hubs' ports, under an id no run process takes.
    env.update(GEI_SECURITY_DIR=str(sec), GEI_DDS_PARTICIPANT_ID="119",
               GEI_DDS_PEERS=f"127.0.0.1:{7400 + 250 * domain + 10},127.0.0.1:{7400 + 250 * domain + 12}")
    dash = Dashboard("--scenario", str(sc), "--domain", str(domain), env=env)
    try:
        out = run(sc, domain, "--security-dir", str(sec))
        deadline = time.time() + 10
        while time.time() < deadline:
            state = json.loads(dash.get("/state.json"))
            if state["finished"] and state["current_step"] == 3:
                break
            time.sleep(0.2)
        rec = recorded(out)
        got = [s["step"] for s in state["steps"] if s["grid"]]
        print(f"the secured dashboard has the GridStates of steps {got}")
        # Its authentication handshake may end after step 0's GridState has left the
        # writer's history (2 samples kept for late joiners): from step 1 on, every step.
        check(got in ([0, 1, 2, 3], [1, 2, 3]), f"the secured dashboard saw steps {got}, expected 0-3 or 1-3")
        for s in (s for s in state["steps"] if s["grid"]):
            k = s["step"]
            energized = sorted(b["name"] for b in s["grid"]["blocks"] if b["energized"])
            closed = sorted(w["name"] for w in s["grid"]["switches"] if w["closed"])
            check(energized == rec[k]["energized"] and closed == rec[k]["closed"],
                  f"step {k}: the secured dashboard has blocks {energized} and switches {closed}, "
                  f"recorded {rec[k]['energized']} and {rec[k]['closed']}")
        # GridEvents keeps the run's steps for late joiners: every step's reaches it,
        # however late its handshake ended.
        with_events = [s["step"] for s in state["steps"] if s["events"] is not None]
        check(with_events == [0, 1, 2, 3], f"GridEvents of steps {with_events} reached the observer, expected 0-3")
    finally:
        rc = dash.stop()
    check(rc == 0, f"dashboard exit code {rc} on SIGTERM")
    print("PASS dashboard secure")


def expect_bad(args, rc, *words, env=None):
    p = subprocess.run([str(DASHBOARD), *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=30, env=env)
    print("$ dashboard", " ".join(args), f"-> {p.returncode}\n{p.stdout.strip()}")
    check(p.returncode == rc, f"dashboard {' '.join(args)}: exit code {p.returncode}, expected {rc}")
    for w in words:
        check(w in p.stdout, f"dashboard {' '.join(args)}: the message does not say '{w}': {p.stdout!r}")
    return p.stdout


def test_bad_input():
    """Bad options and files: exit code 2 and a message naming what is wrong and what is
    expected; --help: the options, exit code 0."""
    check(DASHBOARD.exists(), f"{DASHBOARD} missing: build the dashboard target")
    expect_bad(["--help"], 0, "--replay", "--port", "--scenario")
    expect_bad(["--bogus"], 2, "--bogus")
    expect_bad(["--port", "70000", "--scenario", str(FIVE)], 2, "--port", "65535")
    expect_bad(["--port", "0"], 2, "--scenario FILE is required")
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        expect_bad(["--scenario", str(FIVE), "--domain", "143", "--port", str(port)], 2, f"127.0.0.1:{port}", "in use",
                   "free port")
    empty = scratch("gei_dash_bad_")
    expect_bad(["--replay", str(empty / "nowhere"), "--scenario", str(FIVE)], 2, "does not exist")
    (empty / "summary.json").write_text('{"scenario": "five_houses"}')
    expect_bad(["--replay", str(empty), "--scenario", str(FIVE)], 2, "blocks.csv", "switches.csv", "gfm.csv",
               "GridState.csv", "GridEvents.csv", "grid_sim run --out")
    # A run without --scenario: its scenario by name, in data/scenarios (five_houses is not there).
    for name, header in (("blocks.csv", "step,time,block,energized,island"), ("switches.csv", "step,time,switch,closed"),
                         ("gfm.csv", "step,time,gfm,p_kw,q_kvar,f_hz,soc,energy_kwh,rocof_hz_s,nadir_hz"),
                         ("GridState.csv", "step,time,tg_available,tg_connected,served_houses"),
                         ("GridEvents.csv", "step,time,houses_served,gei_houses_served,restored_kwh,refused_commands,"
                                            "absent_houses,events")):
        (empty / name).write_text(header + "\n")
    expect_bad(["--replay", str(empty)], 2, "five_houses", "--scenario FILE")
    # A damaged file: named with its line.
    (empty / "GridState.csv").write_text("step,time,tg_available,tg_connected,served_houses\n0,09:00,0,0,0\nx,09:15,0,0,0\n")
    expect_bad(["--replay", str(empty), "--scenario", str(FIVE)], 2, "GridState.csv:3", "expected an integer")
    (empty / "GridState.csv").write_text("step,time,tg_available,tg_connected,served_houses\n0,09:00,0,0,0\n")
    (empty / "blocks.csv").write_text("step,time,block,energized,island\n0,09:00,B99,0,-1\n")
    expect_bad(["--replay", str(empty), "--scenario", str(FIVE)], 2, "B99", "another scenario")
    # A live dashboard answers at once (before any run), and stops cleanly on SIGTERM.
    dash = Dashboard("--scenario", str(FIVE), "--domain", "145", env=env_for(145))
    try:
        check('"current_step":-1' in dash.get("/state.json"), "a dashboard without a run shows a step")
        check("<svg id=\"feeder\"" in dash.get("/"), "the page has no feeder drawing")
        try:
            dash.get("/nothing.js")
            fail("an unknown file was served")
        except urllib.error.HTTPError as e:
            check(e.code == 404, f"an unknown file: HTTP {e.code}, expected 404")
        # At most 8 viewers' streams; a ninth is told so, and a viewer gone frees its place.
        viewers = []
        for _ in range(8):
            v = socket.create_connection(("127.0.0.1", dash.port), timeout=5)
            v.sendall(b"GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
            check(v.recv(4096).startswith(b"HTTP/1.1 200"), "a viewer's stream was refused")
            viewers.append(v)
        try:
            dash.get("/events")
            fail("a ninth viewer's stream was accepted")
        except urllib.error.HTTPError as e:
            check(e.code == 503 and b"too many viewers" in e.read(), f"a ninth viewer: HTTP {e.code}, expected 503")
        check('"current_step"' in dash.get("/state.json"), "eight viewers' streams starve the state")
        for v in viewers:
            v.close()
        deadline, again = time.time() + 10, None
        while time.time() < deadline and again is None:
            try:
                with urllib.request.urlopen(dash.url + "events", timeout=5) as r:
                    again = r.status
            except urllib.error.HTTPError:
                time.sleep(0.5)
        check(again == 200, "the streams of viewers gone were not freed within 10 s")
    finally:
        rc = dash.stop()
    check(rc == 0, f"dashboard exit code {rc} on SIGTERM")
    print("PASS dashboard bad input")


TESTS = {"live": test_live, "same_results": test_same_results, "replay": test_replay, "secure": test_secure,
         "bad_input": test_bad_input}

if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in TESTS:
        print(f"usage: dashboard_test.py {{{'|'.join(TESTS)}}}")
        sys.exit(2)
    try:
        TESTS[sys.argv[1]]()
    except BrowserError as e:
        fail(f"headless Chromium: {e}")
