#!/usr/bin/python3
"""Progress of a running scenario on the terminal: step k of K, elapsed, estimated remaining.

    /usr/bin/python3 launch_scripts/progress.py RUN_DIR [TOTAL_STEPS] [--pid PID] [--interval S]

Follows RUN_DIR/logs/grid_sim.log (grid_sim logs "step k/K HH:MM: ..." after each step) and
prints one line per finished step. K is taken from the log when TOTAL_STEPS is not given.
Ends when grid_sim logs "run finished", when process PID has ended, on SIGTERM (after a
last read of the log) or on Ctrl-C. The estimate is the mean wall time per finished step
times the steps left. In a script, beside a run in the foreground (so that Ctrl-C reaches it):
    /usr/bin/python3 launch_scripts/progress.py DIR & prog=$!
    launch_scripts/run_scenario.sh SCENARIO --out DIR || rc=$?
    kill $prog 2>/dev/null; wait $prog 2>/dev/null
"""
import argparse
import os
import pathlib
import re
import signal
import sys
import time

from cli import parse_args

STEP = re.compile(r"step (\d+)/(\d+) (\d\d:\d\d)")


def fmt_s(s):
    s = int(round(s))
    return f"{s // 60}:{s % 60:02d}" if s < 3600 else f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


def alive(pid):
    if pid is None:
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # A finished child that is not reaped yet is a zombie: treat it as ended.
    try:
        return pathlib.Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except (OSError, IndexError):
        return False


STOP = {"requested": False}  # set by SIGTERM: read the log once more, then end


def follow(run_dir, total=None, pid=None, interval=1.0, out=sys.stdout, clock=time.monotonic):
    log = pathlib.Path(run_dir) / "logs" / "grid_sim.log"
    t0 = clock()
    first_step_at = None
    pos = 0
    last_k = 0
    buf = ""
    while True:
        if log.exists():
            with open(log) as f:
                f.seek(pos)
                buf += f.read()
                pos = f.tell()
            lines = buf.split("\n")
            buf = lines.pop()  # an unfinished last line waits for the next read
            for line in lines:
                m = STEP.search(line)
                if m:
                    k, kk, at = int(m.group(1)), int(m.group(2)), m.group(3)
                    K = total or kk
                    now = clock()
                    if first_step_at is None:
                        # start-up is not a step: the estimate uses the steps' own pace from the
                        # second one on, the first line uses the time so far.
                        first_step_at = (now, k)
                    done_since = k - first_step_at[1]
                    per = (now - first_step_at[0]) / done_since if done_since > 0 else (now - t0) / max(k, 1)
                    print(f"step {k} of {K} ({at}) done, elapsed {fmt_s(now - t0)}, "
                          f"estimated remaining {fmt_s(per * max(K - k, 0))}", file=out, flush=True)
                    last_k = k
                elif "run finished" in line:
                    print(f"run finished after {fmt_s(clock() - t0)} ({last_k} steps)", file=out, flush=True)
                    return 0
        if STOP["requested"]:
            return 0
        if not alive(pid):
            print(f"run ended after {fmt_s(clock() - t0)} at step {last_k}"
                  f"{'' if total is None else f' of {total}'}", file=out, flush=True)
            return 0
        time.sleep(interval)


def main(argv=None):
    ap = argparse.ArgumentParser(description="progress of a running scenario (step k of K, elapsed, remaining)")
    ap.add_argument("run_dir")
    ap.add_argument("total_steps", nargs="?", type=int)
    ap.add_argument("--pid", type=int, help="stop following when this process has ended")
    ap.add_argument("--interval", type=float, default=1.0, help="seconds between log reads")
    a = parse_args(ap, argv)
    signal.signal(signal.SIGTERM, lambda *_: STOP.update(requested=True))
    try:
        return follow(a.run_dir, a.total_steps, a.pid, a.interval)
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
