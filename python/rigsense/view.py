"""rigsense.view: a live view of the rig in the browser (docs/live-view.md).

``python -m rigsense.view --connect tcp://127.0.0.1:5560`` subscribes to a runner's PUB socket (a
live rig or a replay, with its ``"preview"`` config section on for the images and the 3-D scene)
and serves a page on loopback (``http://127.0.0.1:8765/``): one pane per camera and Kinect with
its latest thumbnail and the overlays projected into it, a three.js view of the room in the world
frame, and the primitives' current values. The page gets the state as server-sent events
(``/events``) a few times a second; ``/state.json`` is the same state once.

Nothing is downloaded while it runs: three.js comes from the npm package that
``scripts/fetch-web-assets`` puts in the checkout's ``.web/`` (or ``RIGSENSE_THREE_DIR``).
"""
from __future__ import annotations

import argparse
import base64
import ipaddress
import json
import mimetypes
import os
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Dict, Optional

from .optional_imports import require as _require

__all__ = ["ViewState", "RunnerListener", "ViewServer", "find_three", "PREVIEW_PREFIX", "SCENE_TOPIC"]

PREVIEW_PREFIX = "/rigsense/preview/"
SCENE_TOPIC = "/rigsense/preview/scene"
PAGE_DIR = Path(__file__).resolve().parent / "view_page"


def find_three() -> Optional[Path]:
    """The npm package folder of three.js: RIGSENSE_THREE_DIR, else ``.web/node_modules/three`` in
    the first folder above this module that has one (the checkout, for the source and build trees);
    None when there is none."""
    env = os.environ.get("RIGSENSE_THREE_DIR")
    candidates = [Path(env)] if env else [p / ".web" / "node_modules" / "three" for p in Path(__file__).resolve().parents]
    for c in candidates:
        if (c / "build" / "three.module.js").is_file():
            return c
    return None


class ViewState:
    """The latest of everything the runner published, shared by the listener and the HTTP threads."""

    def __init__(self, endpoint: str, lost_after_s: float):
        self.endpoint = endpoint
        self.lost_after_s = lost_after_s
        self._lock = threading.Lock()
        self.primitives: Dict[str, dict] = {}
        self.frames: Dict[str, dict] = {}  # sensor -> {"header", "jpeg", "seq"}
        self.scene: Optional[dict] = None
        self.scene_seq = 0  # counts scenes received, so the page redraws the room only for a new one
        self.messages = 0
        self.last_message_s: Optional[float] = None  # monotonic
        self.runner_losses = 0
        self._was_connected = False
        self._frame_seq = 0

    def add_primitive(self, message: dict):
        with self._lock:
            self.primitives[message.get("topic", "?")] = message
            self._heard()

    def add_frame(self, sensor: str, header: dict, jpeg: bytes):
        with self._lock:
            self._frame_seq += 1
            self.frames[sensor] = {"header": header, "jpeg": jpeg, "seq": self._frame_seq}
            self._heard()

    def set_scene(self, scene: dict):
        with self._lock:
            self.scene = scene
            self.scene_seq += 1
            self._heard()

    def _heard(self):
        self.messages += 1
        self.last_message_s = time.monotonic()

    def runner_status(self) -> dict:
        """{"state": "waiting" | "connected" | "lost", ...}: lost once the runner has been silent for
        lost_after_s after it was heard (ZeroMQ reconnects by itself; the state comes back then)."""
        with self._lock:
            age = None if self.last_message_s is None else time.monotonic() - self.last_message_s
            if age is None:
                state = "waiting"
            elif age <= self.lost_after_s:
                state = "connected"
            else:
                state = "lost"
            if state == "lost" and self._was_connected:
                self.runner_losses += 1
            self._was_connected = state == "connected"
            return {"state": state, "endpoint": self.endpoint, "last_message_age_s": age,
                    "messages": self.messages, "losses": self.runner_losses, "lost_after_s": self.lost_after_s}

    def payload(self, sent_seqs: Dict[str, int], with_images: bool = True) -> dict:
        """The state as the page gets it; frames already sent (by sequence, in `sent_seqs`, which is
        updated) are left out, so a client receives each thumbnail once."""
        runner = self.runner_status()
        with self._lock:
            frames = {}
            for sensor, f in self.frames.items():
                entry = {"header": f["header"], "seq": f["seq"]}
                if with_images and sent_seqs.get(sensor) != f["seq"]:
                    entry["jpeg_base64"] = base64.b64encode(f["jpeg"]).decode("ascii")
                    sent_seqs[sensor] = f["seq"]
                frames[sensor] = entry
            return {"runner": runner, "server_time_s": time.time(), "primitives": dict(self.primitives),
                    "scene": self.scene, "scene_seq": self.scene_seq, "frames": frames}


class RunnerListener(threading.Thread):
    """Subscribes to everything the runner publishes and keeps the latest in a ViewState."""

    def __init__(self, state: ViewState, curve: Optional[dict] = None):
        super().__init__(name="rigsense.view listener", daemon=True)
        self.state = state
        self.curve = curve
        self.stop_event = threading.Event()
        self.bad_messages = 0

    def run(self):
        zmq = _require("zmq", "rigsense.view")
        socket = zmq.Context.instance().socket(zmq.SUB)
        socket.setsockopt(zmq.LINGER, 0)
        socket.setsockopt(zmq.RCVHWM, 1000)
        # a lost runner is retried at most once a second (ZeroMQ's reconnect, no code of ours)
        socket.setsockopt(zmq.RECONNECT_IVL_MAX, 1000)
        if self.curve:
            socket.curve_serverkey = self.curve["server_public"].encode()
            socket.curve_publickey = self.curve["client_public"].encode()
            socket.curve_secretkey = self.curve["client_secret"].encode()
        socket.setsockopt_string(zmq.SUBSCRIBE, "")
        socket.connect(self.state.endpoint)
        try:
            while not self.stop_event.is_set():
                if not socket.poll(200):
                    continue
                self.handle(socket.recv_multipart())
        finally:
            socket.close(0)

    def handle(self, parts):
        try:
            topic = parts[0].decode("utf-8", "replace")
            if topic.startswith(PREVIEW_PREFIX) and topic != SCENE_TOPIC:
                if len(parts) != 3:
                    raise ValueError("a preview image is three parts")
                header = json.loads(parts[1])
                self.state.add_frame(header.get("sensor", topic[len(PREVIEW_PREFIX):]), header, bytes(parts[2]))
            elif topic == SCENE_TOPIC:
                self.state.set_scene(json.loads(parts[1]))
            elif len(parts) == 2:
                self.state.add_primitive(json.loads(parts[1]))
            else:
                raise ValueError(f"{len(parts)} parts")
        except (ValueError, IndexError):
            self.bad_messages += 1


class _Handler(BaseHTTPRequestHandler):
    server_version = "rigsense-view"
    view: "ViewServer"  # set on the subclass ViewServer makes

    def log_message(self, fmt, *args):  # quiet: the page polls several times a second
        pass

    def do_GET(self):
        path = self.path.split("?", 1)[0]
        if path == "/":
            return self._file(PAGE_DIR / "index.html")
        if path == "/events":
            return self._events()
        if path == "/state.json":
            body = json.dumps(self.view.state.payload({}, with_images=False), allow_nan=False,
                              default=str).encode()
            return self._send(200, body, "application/json")
        if path == "/config.json":
            body = json.dumps({"rate_hz": self.view.rate_hz, "three": self.view.three is not None,
                               "endpoint": self.view.state.endpoint}).encode()
            return self._send(200, body, "application/json")
        if path.startswith("/page/"):
            return self._file(PAGE_DIR / path[len("/page/"):], root=PAGE_DIR)
        if path.startswith("/vendor/three/") and self.view.three is not None:
            return self._file(self.view.three / path[len("/vendor/three/"):], root=self.view.three)
        self._send(404, b"not found\n", "text/plain")

    def _send(self, code: int, body: bytes, content_type: str):
        self.send_response(code)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _file(self, path: Path, root: Path = PAGE_DIR):
        path, root = path.resolve(), root.resolve()
        if root not in path.parents or not path.is_file():  # nothing outside the page's own folders
            return self._send(404, b"not found\n", "text/plain")
        kind = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
        if path.suffix == ".js":
            kind = "text/javascript"  # an ES module must be served as JavaScript
        self._send(200, path.read_bytes(), kind)

    def _events(self):
        self.send_response(200)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        sent: Dict[str, int] = {}
        period = 1.0 / self.view.rate_hz
        try:
            self.wfile.write(b"retry: 1000\n\n")  # the page's EventSource retries each second
            while not self.view.stopping.is_set():
                data = json.dumps(self.view.state.payload(sent), allow_nan=False, default=str)
                self.wfile.write(b"data: " + data.encode() + b"\n\n")
                self.wfile.flush()
                self.view.stopping.wait(period)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the page went away


class ViewServer:
    """The HTTP server and the runner listener; `serve_forever()` until `shutdown()`."""

    def __init__(self, endpoint: str, host: str = "127.0.0.1", port: int = 8765, rate_hz: float = 4.0,
                 lost_after_s: float = 2.0, curve: Optional[dict] = None):
        if not rate_hz > 0 or rate_hz > 30:
            raise ValueError(f"rate_hz: must be in (0, 30], got {rate_hz!r}")
        if not lost_after_s > 0:
            raise ValueError(f"lost_after_s: must be positive, got {lost_after_s!r}")
        if "://" not in endpoint:
            raise ValueError(f"endpoint: must be a ZeroMQ endpoint like tcp://127.0.0.1:5560, got {endpoint!r}")
        _require("zmq", "rigsense.view")  # here, so a missing ZeroMQ is said before anything is served
        self.state = ViewState(endpoint, lost_after_s)
        self.rate_hz = rate_hz
        self.three = find_three()
        self.stopping = threading.Event()
        self.listener = RunnerListener(self.state, curve)
        handler = type("Handler", (_Handler,), {"view": self})
        self.httpd = ThreadingHTTPServer((host, port), handler)
        self.httpd.daemon_threads = True

    @property
    def url(self) -> str:
        host, port = self.httpd.server_address[:2]
        return f"http://{host}:{port}/"

    def serve_forever(self):
        self.listener.start()
        try:
            self.httpd.serve_forever(poll_interval=0.2)
        finally:
            self.stopping.set()
            self.listener.stop_event.set()
            self.listener.join(2)
            self.httpd.server_close()

    def shutdown(self):
        self.stopping.set()
        self.httpd.shutdown()


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m rigsense.view",
        description="Serve a live view of a rig runner (its preview stream and primitives) on a local web page.")
    parser.add_argument("--connect", default="tcp://127.0.0.1:5560", help="the runner's PUB endpoint")
    parser.add_argument("--host", default="127.0.0.1", help="address the page is served on (loopback by default)")
    parser.add_argument("--port", type=int, default=8765, help="HTTP port (0: any free one; the URL is printed)")
    parser.add_argument("--allow-remote", action="store_true", help="allow a --host that is not loopback")
    parser.add_argument("--rate", type=float, default=4.0, help="page updates per second (default 4)")
    parser.add_argument("--lost-after", type=float, default=2.0,
                        help="seconds without a message before the page says the runner is lost (default 2)")
    parser.add_argument("--curve", help="JSON file {server_public, client_public, client_secret} for a CURVE runner")
    args = parser.parse_args(argv)
    if not _is_loopback(args.host) and not args.allow_remote:
        parser.error(f"--host {args.host} is not loopback: add --allow-remote to serve the page beyond this machine")
    curve = json.loads(Path(args.curve).read_text()) if args.curve else None
    try:
        server = ViewServer(args.connect, args.host, args.port, args.rate, args.lost_after, curve)
    except (ValueError, OSError, ImportError) as e:
        print(f"rigsense.view: {e}", file=sys.stderr)
        return 2
    if server.three is None:
        print("rigsense.view: three.js not found (run scripts/fetch-web-assets, or set RIGSENSE_THREE_DIR): "
              "the page has no 3-D view", file=sys.stderr)
    print(f"rigsense.view: {server.url} (runner {args.connect})", flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
