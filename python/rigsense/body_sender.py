"""Send bodies to a runner as an external tracker does (the runner's ``tracker`` source).

The thesis's rig has one tracking PC per Kinect, each publishing the bodies its SDK sees; a runner
source of kind ``tracker`` subscribes to it. :class:`BodySender` is such a publisher, and
:func:`play_skeleton` plays a recorded skeleton file (UTKinect-Action3D, or a session's
``skeleton.csv``) into it at recorded speed, as a live tracker would. The message is documented in
docs/runner.md ("External body trackers") and parsed by include/rigsense/rig/body_message.hpp.
"""
from __future__ import annotations

import json
import math
import threading
import time
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

__all__ = [
    "BODY_TOPIC_PREFIX", "JOINT_SETS", "BodySender", "play_skeleton", "read_skeleton_file",
]


BODY_TOPIC_PREFIX = "/rigsense/bodies/"
JOINT_SETS = ("kinect_v1", "kinect_v2", "azure_kinect", "upper_body")


def _joint_names(joint_set: str) -> List[str]:
    from . import body

    return list(body.joint_names(joint_set))


class BodySender:
    """A PUB socket that publishes body messages for one sensor.

    Parameters
    ----------
    endpoint : str
        Where to bind the PUB socket, e.g. ``"tcp://127.0.0.1:5570"`` (the runner's tracker source
        connects to it: its ``uri``).
    sensor : str
        The rig file's sensor id these bodies are seen by (``"kinect0"``).
    joint_set : str
        ``"kinect_v1"`` (20 joints), ``"kinect_v2"`` (25), ``"azure_kinect"`` (32) or
        ``"upper_body"`` (10).
    clock_endpoint : str, optional
        Also bind a REP socket here that answers the runner's clock probes (``{"cmd": "time"}``),
        so it measures this machine's clock offset by round trips (set the source's
        ``clock_endpoint`` to it). Without one the runner estimates the offset from the messages.
    clock_offset_s : float
        Added to this machine's clock in every stamp (tests: a sender whose clock is off).
    """

    def __init__(self, endpoint: str = "tcp://127.0.0.1:5570", sensor: str = "kinect0",
                 joint_set: str = "kinect_v1", clock_endpoint: Optional[str] = None,
                 clock_offset_s: float = 0.0):
        from .optional_imports import require as _require
        zmq = _require("zmq", "rigsense.rig.BodySender")

        if not isinstance(endpoint, str) or "://" not in endpoint:
            raise ValueError(f"endpoint: must be a ZeroMQ endpoint like tcp://127.0.0.1:5570, got {endpoint!r}")
        if not isinstance(sensor, str) or not sensor:
            raise ValueError(f"sensor: must be the rig's sensor id, got {sensor!r}")
        if joint_set not in JOINT_SETS:
            raise ValueError(f"joint_set: must be one of {', '.join(JOINT_SETS)}, got {joint_set!r}")
        if not math.isfinite(clock_offset_s):
            raise ValueError(f"clock_offset_s: must be finite, got {clock_offset_s!r}")
        self.sensor, self.joint_set = sensor, joint_set
        self.joint_names = _joint_names(joint_set)
        self.clock_offset_s = float(clock_offset_s)
        self.sequence = 0
        self._zmq = zmq
        context = zmq.Context.instance()
        # XPUB: a PUB that also hears subscriptions, so wait_for_subscriber() knows when the runner is there.
        self._socket = context.socket(zmq.XPUB)
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.bind(endpoint)
        self.endpoint = self._socket.getsockopt_string(zmq.LAST_ENDPOINT)
        self._subscribed = False
        self._clock_thread = None
        self._stop = threading.Event()
        self.clock_endpoint = None
        if clock_endpoint:
            rep = context.socket(zmq.REP)
            rep.setsockopt(zmq.LINGER, 0)
            rep.bind(clock_endpoint)
            self.clock_endpoint = rep.getsockopt_string(zmq.LAST_ENDPOINT)
            self._clock_thread = threading.Thread(target=self._serve_clock, args=(rep,), daemon=True)
            self._clock_thread.start()

    def now_s(self) -> float:
        """This sender's clock: wall time plus ``clock_offset_s``."""
        return time.time() + self.clock_offset_s

    def _serve_clock(self, rep) -> None:
        zmq = self._zmq
        poller = zmq.Poller()
        poller.register(rep, zmq.POLLIN)
        try:
            while not self._stop.is_set():
                if not dict(poller.poll(50)):
                    continue
                request = rep.recv()
                t_receive = self.now_s()
                try:
                    ok = json.loads(request).get("cmd") == "time"
                except (ValueError, AttributeError):
                    ok = False
                reply = {"ok": True, "t_receive_s": t_receive, "t_send_s": self.now_s()} if ok else \
                    {"ok": False, "error": "this is a body sender's clock: only {\"cmd\": \"time\"}"}
                rep.send_string(json.dumps(reply))
        finally:
            rep.close(0)

    def wait_for_subscriber(self, timeout_s: float = 10.0) -> bool:
        """Block until a runner has subscribed to this sensor's topic (True) or ``timeout_s`` passes."""
        zmq = self._zmq
        deadline = time.monotonic() + timeout_s
        while not self._subscribed:
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            if self._socket.poll(int(left * 1000), zmq.POLLIN):
                event = self._socket.recv()
                if event[:1] == b"\x01" and (BODY_TOPIC_PREFIX + self.sensor).encode().startswith(event[1:]):
                    self._subscribed = True
        return True

    def message(self, bodies: Sequence[Mapping], time_s: Optional[float] = None,
                device_time_s: Optional[float] = None) -> dict:
        """The payload :meth:`send` would publish (see :meth:`send` for the arguments)."""
        out_bodies = []
        for b, body in enumerate(bodies):
            joints = body.get("joints")
            if joints is None:
                raise ValueError(f"bodies[{b}]: needs 'joints'")
            if isinstance(joints, Mapping):
                named = {str(k): [float(x) for x in v] for k, v in joints.items()}
            else:
                xyz = np.asarray(joints, dtype=float)
                if xyz.shape != (len(self.joint_names), 3):
                    raise ValueError(f"bodies[{b}].joints: must be ({len(self.joint_names)}, 3) for "
                                     f"{self.joint_set} or a dict name -> (x, y, z), got shape {xyz.shape}")
                confidence = np.asarray(body.get("confidence", np.ones(len(xyz))), dtype=float)
                if confidence.shape != (len(xyz),):
                    raise ValueError(f"bodies[{b}].confidence: must be ({len(xyz)},), got shape {confidence.shape}")
                named = {name: [*map(float, p), float(c)]
                         for name, p, c in zip(self.joint_names, xyz, confidence) if np.isfinite(p).all() and c > 0}
            out_bodies.append({"id": int(body.get("id", b)), "tracking": body.get("tracking", "tracked"),
                               "joints": named})
        payload = {"sensor": self.sensor, "time_s": self.now_s() if time_s is None else float(time_s),
                   "sequence": self.sequence, "joint_set": self.joint_set, "bodies": out_bodies}
        if device_time_s is not None:
            payload["device_time_s"] = float(device_time_s)
        return payload

    def send(self, bodies: Sequence[Mapping], time_s: Optional[float] = None,
             device_time_s: Optional[float] = None) -> dict:
        """Publish one message and return its payload.

        ``bodies`` is a list of dicts: ``joints`` either a (J, 3) array in this sender's joint set
        (metres, sensor frame; NaN rows are left out) or a dict joint name -> (x, y, z[, confidence]);
        optional ``id`` (default: the list index), ``confidence`` ((J,), in [0, 1]) and ``tracking``
        (``"tracked"``, ``"inferred"``, ``"not_tracked"``). ``time_s`` is the capture time on this
        sender's clock (default: now); ``device_time_s`` the device's own stamp, passed through.
        """
        payload = self.message(bodies, time_s, device_time_s)
        self._socket.send_multipart([(BODY_TOPIC_PREFIX + self.sensor).encode(),
                                     json.dumps(payload, allow_nan=False).encode()])
        self.sequence += 1
        return payload

    def send_raw(self, payload: Union[bytes, str], topic: Optional[str] = None) -> None:
        """Publish a payload as given (tests of the runner's handling of bad input)."""
        data = payload.encode() if isinstance(payload, str) else bytes(payload)
        self._socket.send_multipart([(topic or BODY_TOPIC_PREFIX + self.sensor).encode(), data])

    def close(self) -> None:
        self._stop.set()
        if self._clock_thread is not None:
            self._clock_thread.join()
        self._socket.close(0)

    def __enter__(self) -> "BodySender":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_skeleton_file(path: Union[str, Path], sensor: Optional[str] = None) -> Dict[str, object]:
    """A recorded skeleton file as ``{"joint_set", "timestamps_s" (T,), "joints" (T, J, 3)}``.

    ``path`` is a UTKinect-Action3D joints file (``joints_s01_e01.txt``: Kinect v1, 20 joints), a
    session folder (``sensor``'s skeleton stream, default the first one; 10 upper-body joints), or a
    session's ``skeleton.csv`` itself (its folder's session is read). Joints not tracked are NaN.
    """
    path = Path(path)
    if not path.exists():
        raise ValueError(f"path: no such file or folder {path}")
    if path.is_file() and path.suffix == ".txt":
        from . import body

        seq = body.load_utkinect(str(path))
        return {"joint_set": "kinect_v1", "timestamps_s": np.asarray(seq["timestamps_s"], dtype=float),
                "joints": np.asarray(seq["joints"], dtype=float)}
    from . import world

    folder = path.parent.parent if path.is_file() else path
    if path.is_file():
        sensor = sensor or path.parent.name
    session = world.open_session(str(folder))
    streams = [s for s in session.streams if s.kind == "skeleton" and (sensor is None or s.sensor == sensor)]
    if not streams:
        raise ValueError(f"path: {folder} holds no skeleton stream" + (f" of {sensor}" if sensor else ""))
    stream = streams[0]
    joints = np.asarray(stream.joints, dtype=float).copy()
    joints[~np.asarray(stream.tracked, dtype=bool)] = np.nan
    return {"joint_set": "upper_body", "timestamps_s": np.asarray(stream.timestamps_s, dtype=float),
            "joints": joints}


def play_skeleton(path: Union[str, Path], endpoint: str = "tcp://127.0.0.1:5570", sensor: str = "kinect0",
                  speed: float = 1.0, start_s: float = 0.0, duration_s: Optional[float] = None,
                  clock_endpoint: Optional[str] = None, wait_for_subscriber_s: float = 10.0,
                  from_sensor: Optional[str] = None, progress=None) -> int:
    """Play a recorded skeleton file into a runner's tracker source at recorded speed.

    Each recorded skeleton is sent when its time comes (``speed`` 2 plays twice as fast), stamped
    with this machine's clock at that moment, as a live tracker stamps a capture; the recorded
    time goes along as ``device_time_s``. ``start_s`` / ``duration_s`` pick a part (seconds from
    the file's first skeleton). Waits up to ``wait_for_subscriber_s`` for the runner to subscribe
    first, so nothing is sent into the void. Returns how many messages it sent.
    """
    if not speed > 0:
        raise ValueError(f"speed: must be positive, got {speed!r}")
    recording = read_skeleton_file(path, from_sensor)
    t = recording["timestamps_s"]
    joints = recording["joints"]
    if len(t) == 0:
        raise ValueError(f"path: {path} holds no skeleton")
    keep = (t - t[0] >= start_s) & ((t - t[0] <= start_s + duration_s) if duration_s is not None else True)
    t, joints = t[keep], joints[keep]
    sent = 0
    with BodySender(endpoint, sensor, str(recording["joint_set"]), clock_endpoint) as sender:
        if wait_for_subscriber_s > 0 and not sender.wait_for_subscriber(wait_for_subscriber_s):
            raise TimeoutError(f"{sender.endpoint}: no runner subscribed within {wait_for_subscriber_s} s")
        start = time.monotonic()
        for k in range(len(t)):
            due = start + (t[k] - t[0]) / speed
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            tracked = np.isfinite(joints[k]).all(axis=1)
            bodies = [{"id": 0, "joints": joints[k]}] if tracked.any() else []
            sender.send(bodies, device_time_s=float(t[k]))
            sent += 1
            if progress is not None:
                progress(k + 1, len(t))
        time.sleep(0.2)  # let the last message leave before the socket closes (linger 0)
    return sent
