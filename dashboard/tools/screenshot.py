#!/usr/bin/python3
"""A PNG of a dashboard page, from headless Chromium.

    dashboard/tools/screenshot.py URL OUT.png [--size 1600x1000] [--step K] [--wait S]

--step K waits (live) until the page shows step K, or (replay) moves the slider to K;
--wait S is the longest wait for it (default 600 s).
"""
import argparse
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from cdp import Browser, BrowserError  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("url")
    ap.add_argument("out")
    ap.add_argument("--size", default="1600x1000")
    ap.add_argument("--step", type=int, default=None)
    ap.add_argument("--wait", type=float, default=600)
    a = ap.parse_args()
    try:
        w, h = (int(v) for v in a.size.split("x"))
    except ValueError:
        ap.error(f"--size '{a.size}': expected WIDTHxHEIGHT, e.g. 1600x1000")
    try:
        with Browser(w, h) as b:
            b.open(a.url)
            if not b.wait_for("document.body.dataset.version !== undefined", 30):
                sys.exit(f"screenshot: {a.url} never showed a state")
            if a.step is not None:
                if b.eval("document.getElementById('replay-bar').hidden === false"):
                    b.eval(f"(() => {{ const s = document.getElementById('slider'); s.value = '{a.step}';"
                           " s.dispatchEvent(new Event('input')); return true; })()")
                if not b.wait_for(f"Number(document.getElementById('step').dataset.step) >= {a.step}", a.wait, 0.5):
                    sys.exit(f"screenshot: the page did not reach step {a.step} within {a.wait} s")
            time.sleep(0.5)
            b.screenshot(a.out, w, h)
    except BrowserError as e:
        sys.exit(f"screenshot: {e}")
    print(f"screenshot: {a.out}")


if __name__ == "__main__":
    main()
