"""A real headless Chromium driven over the DevTools protocol, for the live view's browser test.

`--remote-debugging-pipe` makes Chromium read protocol commands (JSON, NUL-terminated) on its file
descriptor 3 and answer on 4: no port, no websocket library. One page is opened and kept, so a
test can watch it over time (a runner stopped and restarted) from the page's own state.
"""
from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path
from typing import Optional

CANDIDATES = ("chromium", "chromium-browser", "google-chrome")


def chromium_binary() -> Optional[str]:
    """RIGSENSE_CHROMIUM, else the first of chromium, chromium-browser, google-chrome on PATH."""
    env = os.environ.get("RIGSENSE_CHROMIUM")
    if env:
        return env if Path(env).exists() else None
    for name in CANDIDATES:
        found = shutil.which(name)
        if found:
            return found
    return None


class Chromium:
    def __init__(self, binary: str, width: int = 1600, height: int = 1000, log: Optional[Path] = None):
        self.profile = tempfile.mkdtemp(prefix="rigsense-chromium-")
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def child_fds():  # the protocol's fixed descriptors in the child: 3 commands in, 4 answers out
            # via copies above both, since either pipe end may itself be descriptor 3 or 4
            high_in, high_out = os.dup2(to_browser_r, 100), os.dup2(from_browser_w, 101)
            os.dup2(high_in, 3)
            os.dup2(high_out, 4)
            os.set_inheritable(3, True)
            os.set_inheritable(4, True)

        flags = [
            "--headless", "--remote-debugging-pipe", f"--user-data-dir={self.profile}",
            "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--mute-audio",
            # as root (CI containers) Chromium refuses to start sandboxed
            *(["--no-sandbox"] if os.geteuid() == 0 else []),
            # WebGL without a GPU: ANGLE on SwiftShader, which Chromium keeps behind this flag
            "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
            f"--window-size={width},{height}", "about:blank",
        ]
        self._log = open(log, "wb") if log else subprocess.DEVNULL
        self.process = subprocess.Popen([binary, *flags], preexec_fn=child_fds, close_fds=False,
                                        stdin=subprocess.DEVNULL, stdout=self._log, stderr=self._log)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._next_id = 0
        self._answers: dict = {}
        self._cond = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        target = self.send("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.send("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        self.send("Page.enable", session=True)
        self.send("Emulation.setDeviceMetricsOverride", session=True, width=width, height=height,
                  deviceScaleFactor=1, mobile=False)

    def _read(self):
        buffer = b""
        while True:
            try:
                chunk = os.read(self._from_browser, 1 << 16)
            except OSError:
                chunk = b""
            if not chunk:
                with self._cond:
                    self._answers["closed"] = True
                    self._cond.notify_all()
                return
            buffer += chunk
            while b"\0" in buffer:
                raw, buffer = buffer.split(b"\0", 1)
                message = json.loads(raw)
                if "id" in message:
                    with self._cond:
                        self._answers[message["id"]] = message
                        self._cond.notify_all()

    def send(self, method: str, session: bool = False, timeout_s: float = 30, **params):
        """One protocol command; returns its result, raises RuntimeError with its error."""
        self._next_id += 1
        command = {"id": self._next_id, "method": method, "params": params}
        if session:
            command["sessionId"] = self.session
        os.write(self._to_browser, json.dumps(command).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while self._next_id not in self._answers:
                if self._answers.get("closed"):
                    raise RuntimeError(f"chromium closed the protocol pipe during {method}")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"chromium: no answer to {method} in {timeout_s} s")
                self._cond.wait(left)
            answer = self._answers.pop(self._next_id)
        if "error" in answer:
            raise RuntimeError(f"chromium: {method}: {answer['error']}")
        return answer.get("result", {})

    def navigate(self, url: str):
        self.send("Page.navigate", session=True, url=url)

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page (JSON-serialisable values)."""
        result = self.send("Runtime.evaluate", session=True, expression=expression, returnByValue=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"page: {result['exceptionDetails']}")
        return result["result"].get("value")

    def page_state(self) -> dict:
        """The live view's own state: the JSON it writes into #view-state."""
        text = self.evaluate("(document.getElementById('view-state') || {}).textContent || '{}'")
        return json.loads(text)

    def wait_for(self, predicate, timeout_s: float, what: str) -> dict:
        """Polls page_state() until predicate(state) holds; AssertionError naming `what` and the
        last state otherwise."""
        deadline = time.monotonic() + timeout_s
        state = {}
        while time.monotonic() < deadline:
            state = self.page_state()
            try:
                if predicate(state):
                    return state
            except (KeyError, TypeError, IndexError):
                pass
            time.sleep(0.2)
        raise AssertionError(f"the page did not show {what} in {timeout_s} s; its state: {json.dumps(state)[:3000]}")

    def screenshot(self, path: Path):
        data = self.send("Page.captureScreenshot", session=True, format="png")["data"]
        Path(path).write_bytes(base64.b64decode(data))

    def close(self):
        try:
            self.send("Browser.close", timeout_s=5)
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        for fd in (self._to_browser, self._from_browser):
            try:
                os.close(fd)
            except OSError:
                pass
        if self._log is not subprocess.DEVNULL:
            self._log.close()
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
