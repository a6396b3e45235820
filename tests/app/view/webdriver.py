"""A small W3C WebDriver client (Python's standard library only) for Debian's chromedriver and
chromium: enough to open a page, run script in it, click, type, scroll, drag, read the browser's
console log and take a screenshot. Used by the viewer's browser test."""

import base64
import json
import os
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.error
import urllib.request

ELEMENT = "element-6066-11e4-a52e-4f735466cecf"  # the W3C element reference key

# Chromium on a machine with no network: the flags the machine's notes say it needs, and
# nothing it would fetch at start (component updates, sync, background networking).
CHROMIUM_ARGS = [
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic",
    "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-extensions", "--window-size=1400,900", "--force-device-scale-factor=1",
]


class WebDriverError(RuntimeError):
    pass


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Browser:
    def __init__(self, chromium="/usr/bin/chromium", chromedriver="/usr/bin/chromedriver"):
        for exe in (chromium, chromedriver):
            if not shutil.which(exe):
                raise WebDriverError(f"{exe} not found: install Debian's chromium and chromium-driver "
                                     "(scripts/setup-debian.sh does)")
        self.port = _free_port()
        self.profile = tempfile.mkdtemp(prefix="slipstep-view-chromium-")
        self.log = open(os.path.join(self.profile, "chromedriver.log"), "w")
        self.driver = subprocess.Popen([chromedriver, f"--port={self.port}"], stdout=self.log, stderr=subprocess.STDOUT)
        self.base = f"http://127.0.0.1:{self.port}"
        deadline = time.monotonic() + 30
        while True:
            try:
                if self._call("GET", "/status")["ready"]:
                    break
            except (OSError, WebDriverError):
                pass
            if time.monotonic() > deadline:
                self.close()
                raise WebDriverError("chromedriver did not become ready within 30 s")
            time.sleep(0.1)
        caps = {"browserName": "chrome",
                "goog:chromeOptions": {"binary": chromium, "args": CHROMIUM_ARGS + [f"--user-data-dir={self.profile}/ud"]},
                "goog:loggingPrefs": {"browser": "ALL"}}
        self.session = self._call("POST", "/session", {"capabilities": {"alwaysMatch": caps}})["sessionId"]

    def _call(self, method, path, body=None, timeout=60):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=timeout) as r:
                answer = json.loads(r.read().decode())
        except urllib.error.HTTPError as e:
            raise WebDriverError(f"{method} {path}: {e.code} {e.read().decode()[:2000]}") from None
        return answer.get("value")

    def _s(self, method, path, body=None):
        return self._call(method, f"/session/{self.session}{path}", body)

    def open(self, url):
        self._s("POST", "/url", {"url": url})

    def script(self, source, *args):
        """Runs `source` as a function body in the page and returns its value."""
        return self._s("POST", "/execute/sync", {"script": source, "args": list(args)})

    def find(self, css):
        return self._s("POST", "/element", {"using": "css selector", "value": css})[ELEMENT]

    def click(self, css):
        self._s("POST", f"/element/{self.find(css)}/click", {})

    def keys(self, css, text):
        self._s("POST", f"/element/{self.find(css)}/value", {"text": text})

    def actions(self, sources):
        self._s("POST", "/actions", {"actions": sources})
        self._s("DELETE", "/actions")

    def wheel(self, x, y, delta_y):
        """A mouse wheel turn at viewport pixel (x, y)."""
        self.actions([{"type": "wheel", "id": "wheel", "actions": [
            {"type": "scroll", "x": int(x), "y": int(y), "deltaX": 0, "deltaY": int(delta_y), "duration": 0}]}])

    def drag(self, x, y, dx, dy):
        """Left button pressed at viewport pixel (x, y), moved by (dx, dy), released."""
        self.actions([{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"}, "actions": [
            {"type": "pointerMove", "x": int(x), "y": int(y), "duration": 0},
            {"type": "pointerDown", "button": 0},
            {"type": "pointerMove", "x": int(x + dx / 2), "y": int(y + dy / 2), "duration": 50},
            {"type": "pointerMove", "x": int(x + dx), "y": int(y + dy), "duration": 50},
            {"type": "pointerUp", "button": 0}]}])

    def console(self):
        """The browser's log entries since the last call: [{level, message, source}]."""
        return self._s("POST", "/se/log", {"type": "browser"})

    def screenshot(self, file):
        with open(file, "wb") as f:
            f.write(base64.b64decode(self._s("GET", "/screenshot")))

    def close(self):
        try:
            if getattr(self, "session", None):
                self._s("DELETE", "")
        except (OSError, WebDriverError):
            pass
        self.driver.terminate()
        try:
            self.driver.wait(10)
        except subprocess.TimeoutExpired:
            self.driver.kill()
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
