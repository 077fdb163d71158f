"""Headless Chromium driven over its DevTools protocol (Debian's chromium and
python3-websocket): open a page, evaluate JavaScript in it, take a screenshot.

    with Browser() as b:
        b.open("http://127.0.0.1:8050/")
        b.wait_for("document.body.dataset.version !== undefined", 10)
        print(b.eval("document.getElementById('step').dataset.step"))
        b.screenshot("page.png", 1600, 1000)
"""
import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import urllib.request

import websocket  # python3-websocket


class BrowserError(RuntimeError):
    pass


def free_port():
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One headless Chromium with one page; stopped by its PID on close()."""

    def __init__(self, width=1600, height=1000, timeout_s=30):
        exe = find_chromium()
        if exe is None:
            raise BrowserError("chromium not found on PATH (apt-get install chromium; launch_scripts/setup.sh does)")
        self.profile = tempfile.mkdtemp(prefix="gei_chromium_")
        self.port = free_port()
        # --no-sandbox: Chromium's sandbox refuses to run as root (CI containers).
        cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--no-default-browser-check",
               "--disable-extensions", "--disable-background-networking", "--disable-dev-shm-usage",
               f"--remote-debugging-port={self.port}", f"--user-data-dir={self.profile}",
               f"--window-size={width},{height}", "about:blank"]
        self.log = open(os.path.join(self.profile, "chromium.log"), "w")
        # Chromium's own scratch folders (org.chromium.Chromium.*) go to TMPDIR: inside the
        # profile, so that close() removes them with it.
        scratch = os.path.join(self.profile, "tmp")
        os.mkdir(scratch)
        # Its own process group (its id the browser's PID), so that close() stops the helper
        # processes Chromium starts too: one still running wrote into the profile after it
        # was removed, leaving an empty profile folder behind.
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT, env={**os.environ, "TMPDIR": scratch},
                                     start_new_session=True)
        self.ws = None
        self.next_id = 0
        deadline = time.time() + timeout_s
        target = None
        while time.time() < deadline and target is None:
            if self.proc.poll() is not None:
                raise BrowserError(f"chromium exited with code {self.proc.returncode}; log: {self.log.name}")
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/json/list", timeout=2) as r:
                    pages = [t for t in json.load(r) if t.get("type") == "page"]
                    target = pages[0] if pages else None
            except OSError:
                time.sleep(0.2)
        if target is None:
            self.close()
            raise BrowserError(f"chromium's DevTools did not answer on port {self.port} within {timeout_s} s")
        self.ws = websocket.create_connection(target["webSocketDebuggerUrl"], timeout=timeout_s)
        self.call("Page.enable")
        self.call("Runtime.enable")

    def call(self, method, **params):
        self.next_id += 1
        my_id = self.next_id
        self.ws.send(json.dumps({"id": my_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == my_id:
                if "error" in msg:
                    raise BrowserError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def open(self, url):
        self.call("Page.navigate", url=url)

    def eval(self, expression):
        """The value of a JavaScript expression in the page (JSON-serializable)."""
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise BrowserError(f"JavaScript '{expression}' threw: {r['exceptionDetails'].get('text')} "
                               f"{r['exceptionDetails'].get('exception', {}).get('description', '')}")
        return r["result"].get("value")

    def wait_for(self, expression, timeout_s, poll_s=0.1):
        """Polls until the expression is truthy; its value, or None at the timeout."""
        deadline = time.time() + timeout_s
        while time.time() < deadline:
            try:
                v = self.eval(expression)
                if v:
                    return v
            except BrowserError:
                pass
            time.sleep(poll_s)
        return None

    def screenshot(self, path, width, height):
        self.call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1, mobile=False)
        time.sleep(0.3)
        data = self.call("Page.captureScreenshot", format="png")["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))

    def close(self):
        if self.ws is not None:
            try:
                self.ws.close()
            except OSError:
                pass
            self.ws = None
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._stop_group()
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)

    def _stop_group(self):
        """Kills what is left of the browser's process group and waits until it is gone."""
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            return
        deadline = time.time() + 5
        while time.time() < deadline:
            try:
                os.killpg(self.proc.pid, 0)
            except ProcessLookupError:
                return
            time.sleep(0.05)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
