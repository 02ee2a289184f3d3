"""rigsense.rig: read what the rig runner publishes (docs/runner.md).

The runner (``rigsense-runner``) publishes the 25 perception primitives of report 001 over ZeroMQ,
one topic per primitive named like the seed's YARP ports (``/sensoryInterpretation/getArmAngle:o``),
each message a two-part ``[topic, JSON payload]`` with ``timestamp_s``, ``vector`` (the seed's
layout; ``None`` where a value is missing), ``state`` (1 valid, 0 not) and ``note`` (why not).
"""
from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Dict, Iterable, Iterator, List, Optional, Sequence, Union

from .optional_imports import require as _require
from ._rig import *  # noqa: F401,F403
from .body_sender import BodySender, play_skeleton, read_skeleton_file  # noqa: F401

__all__ = [
    "PRIMITIVE_TOPICS", "PEOPLE_VALUES_PER_PERSON", "BodySender", "play_skeleton", "read_skeleton_file", "control",
    "people_of", "people_time_per_category", "read_log", "subscribe", "write_report",
]


#: The 25 primitives (Table 2.1) and their topics, in F-number order.
PRIMITIVE_TOPICS: List[str] = [
    "/sensoryInterpretation/" + name + ":o"
    for name in (
        "checkMutualGaze", "getArmAngle", "getBody", "getBodyPose", "getEyeGaze", "getEyes", "getFaces",
        "getGripLocation", "getHands", "getHead", "getHeadGaze", "getHeadGaze2", "getObjects", "getObjects2",
        "getObjectTableDistance", "getSoundDirection", "identifyFace", "identifyFaceExpression",
        "identifyObject", "identifyTrajectory", "identifyVoice", "recognizeSpeech", "trackFace",
        "trackHand", "trackObject",
    )
]


def _check_topics(topics) -> List[str]:
    if topics is None:
        return [""]
    if isinstance(topics, (str, bytes)):
        topics = [topics]
    out = []
    for topic in topics:
        if not isinstance(topic, str):
            raise ValueError(f"topics: each topic must be a str prefix, got {topic!r}")
        out.append(topic)
    return out


def subscribe(address: str, topics: Union[None, str, Sequence[str]] = None, timeout_s: Optional[float] = None,
              curve: Optional[Dict[str, str]] = None) -> Iterator[dict]:
    """Yield the decoded messages a runner (or a node) publishes.

    Parameters
    ----------
    address : str
        The runner's PUB endpoint, e.g. ``"tcp://127.0.0.1:5560"``.
    topics : str or sequence of str, optional
        Topic prefixes to receive (ZeroMQ prefix matching); ``None`` receives everything.
    timeout_s : float, optional
        Stop (end the iteration) after this long without a message; ``None`` waits forever.
    curve : dict, optional
        ``{"server_public", "client_public", "client_secret"}`` (Z85) for a CURVE-protected runner.

    Yields
    ------
    dict
        The payload (``topic``, ``function``, ``timestamp_s``, ``vector``, ``state``, ``seq``,
        ``latency_ms``, ``note``...), ``vector`` entries ``None`` -> ``nan``.
    """
    zmq = _require("zmq", "rigsense.rig.subscribe")  # here, so the rest of rigsense works without it

    if not isinstance(address, str) or "://" not in address:
        raise ValueError(f"address: must be a ZeroMQ endpoint like tcp://127.0.0.1:5560, got {address!r}")
    if timeout_s is not None and not timeout_s > 0:
        raise ValueError(f"timeout_s: must be positive, got {timeout_s!r}")
    prefixes = _check_topics(topics)
    context = zmq.Context.instance()
    socket = context.socket(zmq.SUB)
    socket.setsockopt(zmq.LINGER, 0)
    socket.setsockopt(zmq.RCVHWM, 100000)
    if curve:
        try:
            socket.curve_serverkey = curve["server_public"].encode()
            socket.curve_publickey = curve["client_public"].encode()
            socket.curve_secretkey = curve["client_secret"].encode()
        except KeyError as missing:
            raise ValueError(f"curve: missing key {missing}") from None
    for prefix in prefixes:
        socket.setsockopt_string(zmq.SUBSCRIBE, prefix)
    socket.connect(address)
    poller = zmq.Poller()
    poller.register(socket, zmq.POLLIN)
    try:
        while True:
            ready = dict(poller.poll(None if timeout_s is None else int(timeout_s * 1000)))
            if socket not in ready:
                return
            parts = socket.recv_multipart()
            if len(parts) < 2:
                continue
            try:
                message = json.loads(parts[-1])
            except ValueError:
                continue
            message["vector"] = [float("nan") if v is None else v for v in message.get("vector", [])]
            yield message
    finally:
        socket.close(0)


def control(address: str, cmd: str, timeout_s: float = 2.0, **fields) -> dict:
    """Send one request to a runner's REP control socket and return the reply.

    ``cmd`` is ``"status"``, ``"start"``, ``"stop"``, ``"set_threshold"`` (with ``name`` and
    ``value``), ``"time"`` or ``"shutdown"``. Raises ``TimeoutError`` when nobody answers.
    """
    zmq = _require("zmq", "rigsense.rig.control")

    if not isinstance(cmd, str) or not cmd:
        raise ValueError(f"cmd: must be a non-empty str, got {cmd!r}")
    socket = zmq.Context.instance().socket(zmq.REQ)
    socket.setsockopt(zmq.LINGER, 0)
    socket.connect(address)
    try:
        socket.send_string(json.dumps(dict(cmd=cmd, **fields)))
        if not socket.poll(int(timeout_s * 1000)):
            raise TimeoutError(f"{address}: no reply to {cmd!r} within {timeout_s} s")
        return json.loads(socket.recv())
    finally:
        socket.close(0)


def read_log(path: Union[str, Path]) -> List[dict]:
    """The messages of a runner's JSONL log (``OUTPUT/primitives.jsonl``), in order."""
    path = Path(path)
    if not path.exists():
        raise ValueError(f"path: no such log {path}")
    with path.open() as lines:
        return [json.loads(line) for line in lines if line.strip()]


#: ``/rigsense/people:o``'s values per person: id, is_child, head x, y, z, shoulder centre x, y, z,
#: unseen_s.
PEOPLE_VALUES_PER_PERSON = 9


def people_of(message) -> List[dict]:
    """The people of a ``/rigsense/people:o`` message (or its ``vector``): ``[{"id", "is_child",
    "head_in_world" (3,), "torso_in_world" (3,) (the shoulder centre), "unseen_s"}]``, metres,
    world frame; ``unseen_s`` is 0 for a person seen now, else how long ago a sensor last saw it
    (the child hidden behind someone, kept where it was last seen). Raises ValueError on a vector
    of the wrong length."""
    import numpy as np
    v = message["vector"] if isinstance(message, dict) else message
    n = int(v[0]) if v else 0
    if len(v) != 1 + PEOPLE_VALUES_PER_PERSON * n:
        raise ValueError(f"people: {len(v)} values; {n} people need {1 + PEOPLE_VALUES_PER_PERSON * n}")
    out = []
    for k in range(n):
        p = [np.nan if x is None else float(x) for x in v[1 + PEOPLE_VALUES_PER_PERSON * k:1 + PEOPLE_VALUES_PER_PERSON * (k + 1)]]
        out.append({"id": int(p[0]), "is_child": p[1] > 0.5, "head_in_world": np.array(p[2:5]),
                    "torso_in_world": np.array(p[5:8]), "unseen_s": p[8]})
    return out


def _child_ids(log: List[dict]) -> Dict[int, int]:
    """Per person id, in how many frame sets ``/rigsense/people:o`` marked it the child."""
    counts: Dict[int, int] = {}
    for m in log:
        if m.get("topic") != "/rigsense/people:o" or m.get("state") != 1:
            continue
        for person in people_of(m):
            if person["is_child"]:
                counts[person["id"]] = counts.get(person["id"], 0) + 1
    return counts


def people_time_per_category(run_dir: Union[str, Path], rig=None, floor_y: Optional[float] = None,
                             up=(0.0, 1.0, 0.0), max_gap_s: float = 2.0) -> Dict[int, dict]:
    """Per tracked person of a run (``OUTPUT/people.csv``), the seconds per zone and per posture.

    Thesis §VI.C with the library's kernels: zones are the two halves of the floor split at the
    midpoint between the rig's first two Kinects (``body.ZoneMap.split_between``; without a rig or
    a second Kinect, at x = 0), postures come from ``body.PostureClassifier`` on the upper body (head
    height above the floor at ``floor_y``; without it posture is not reported), seconds from
    ``body.TimeAccounting`` (an interval goes to the first frame's category, gaps over ``max_gap_s``
    are dropped). Returns ``{person id: {"frames", "first_s", "last_s", "child_sets", "zones",
    "posture"}}``.
    """
    import numpy as np

    from . import body

    run_dir = Path(run_dir)
    path = run_dir / "people.csv"
    if not path.exists():
        raise ValueError(f"run_dir: no people.csv in {run_dir} (a runner run with the skeleton module writes it)")
    people = body.read_trajectory_log(str(path))
    joints, times, ids = people["joints"], people["timestamps_s"], people["body_ids"]
    kinects = [s for s in (rig.sensors if rig is not None else []) if s.kind.startswith("kinect")]
    up = np.asarray(up, dtype=float)
    if len(kinects) >= 2:
        a, b = kinects[0], kinects[1]
        zones = body.ZoneMap.split_between(f"near {a.id}", np.asarray(a.world_from_sensor.t), f"near {b.id}",
                                           np.asarray(b.world_from_sensor.t), up)
    else:
        zones = body.ZoneMap.split_between("x < 0", [-1.0, 0.0, 0.0], "x >= 0", [1.0, 0.0, 0.0], up)
    log = read_log(run_dir / "primitives.jsonl") if (run_dir / "primitives.jsonl").exists() else []
    child_sets = _child_ids(log)
    out: Dict[int, dict] = {}
    for pid in sorted(set(int(i) for i in ids)):
        rows = np.flatnonzero(ids == pid)
        t, j = times[rows], joints[rows]
        torso = np.nanmean(j[:, [0, 2, 6]], axis=1)  # shoulder centre and shoulders, as the tracker's torso
        zone_time = body.TimeAccounting(max_gap_s)
        for when, name in zip(t, zones.zone_names(torso)):
            zone_time.add(float(when), name)
        entry = {"frames": int(len(rows)), "first_s": float(t[0]), "last_s": float(t[-1]),
                 "child_sets": child_sets.get(pid, 0), "zones": dict(zone_time.seconds), "posture": None}
        if floor_y is not None:
            classifier = body.PostureClassifier("upper_body", body.PostureOptions(floor_y=float(floor_y), up=up))
            posture_time = body.TimeAccounting(max_gap_s)
            for when, frame in zip(t, j):
                posture_time.add(float(when), classifier.push(frame, float(when), "upper_body"))
            entry["posture"] = dict(posture_time.seconds)
        out[pid] = entry
    return out


def write_report(run_dir: Union[str, Path], session_dir: Union[None, str, Path] = None,
                 scores: Optional[dict] = None, floor_y: Optional[float] = None) -> Path:
    """Write ``report.md`` and its PNGs into ``run_dir`` from a runner's outputs.

    Reads ``status.json`` (per-stream fps, drops, latency), ``trajectory.csv`` (the child's head per
    frame, the thesis's CSV log), ``people.csv`` (every tracked person) and ``primitives.jsonl``;
    tabulates time per zone and per posture for each person (:func:`people_time_per_category`: the
    library's ZoneMap, PostureClassifier and TimeAccounting; posture needs ``floor_y``), draws the
    child's pie charts (§VI.C, Fig. 24) and trajectory (Fig. 25) with ``rigsense.plots``; includes
    the scorer's table when ``scores`` (``rigsense.score`` JSON) is given, and with ``session_dir``
    the session's rig as frusta (``rig.png``, ``rigsense.draw.draw_rig``). Returns the report's path.
    """
    import numpy as np

    run_dir = Path(run_dir)
    status_file = run_dir / "status.json"
    if not status_file.exists():
        raise ValueError(f"run_dir: no status.json in {run_dir} (did the runner finish?)")
    status = json.loads(status_file.read_text())
    lines = ["# rigsense-runner report", ""]
    if session_dir:
        lines += [f"Session: `{session_dir}`", ""]
    lines += [f"Frame sets: {status.get('frame_sets')}, messages published: {status.get('messages')}, "
              f"latency frame-in to publish: median {status['latency_ms'].get('median_all')} ms",
              "", "| stream | frames read | dropped | corrupt | processed | fps end to end |", "|---|---|---|---|---|---|"]
    for key, s in sorted(status.get("streams", {}).items()):
        lines.append(f"| {key} | {s.get('frames', '')} | {s.get('dropped', '')} | {s.get('corrupt', '')} | "
                     f"{s.get('processed', '')} | {s.get('processed_fps', 0):.1f} |")
    log = read_log(run_dir / "primitives.jsonl") if (run_dir / "primitives.jsonl").exists() else []
    if log:
        lines += ["", "| topic | messages | valid |", "|---|---|---|"]
        counts: Dict[str, List[int]] = {}
        for m in log:
            c = counts.setdefault(m["topic"], [0, 0])
            c[0] += 1
            c[1] += int(m["state"] == 1)
        for topic in sorted(counts):
            lines.append(f"| {topic} | {counts[topic][0]} | {counts[topic][1]} |")
    if scores is not None:
        lines += ["", "## Scorer (rigsense.score)", "", "| metric | value |", "|---|---|"]
        for k, v in scores.items():
            if not isinstance(v, (dict, list)):
                lines.append(f"| {k} | {v} |")
    trajectory = run_dir / "trajectory.csv"
    rows = np.genfromtxt(trajectory, delimiter=",", skip_header=1, ndmin=2) if trajectory.exists() else np.empty((0, 7))
    if rows.size and rows.shape[0] >= 2:
        from . import plots

        t, head = rows[:, 0], rows[:, 1:4]
        plots.trajectory_scatter(head, horizontal=("x", "z"), colour_by=t - t[0], title="The child's head",
                                 path=run_dir / "trajectory.png")
        lines += ["", "## The child's trajectory (thesis §VI.B)", "", "![trajectory](trajectory.png)"]
    if (run_dir / "people.csv").exists():
        from . import plots, world

        rig = None
        if session_dir is not None:
            try:
                rig = world.open_session(str(session_dir)).rig
            except Exception:  # the report goes on without the rig's zones
                rig = None
        people = people_time_per_category(run_dir, rig, floor_y)
        lines += ["", "## Time per category, per person (thesis §VI.C)", "",
                  "Zones: the floor split midway between the first two Kinects (x = 0 without a rig); posture: "
                  + (f"head height above the floor at y = {floor_y} m." if floor_y is not None
                     else "not reported (write_report(floor_y=...) gives the floor)."), "",
                  "| person | child in sets | frames | seen | zones (s) | posture (s) |", "|---|---|---|---|---|---|"]
        for pid, p in people.items():
            zones_text = ", ".join(f"{k} {v:.1f}" for k, v in sorted(p["zones"].items()))
            posture_text = ", ".join(f"{k} {v:.1f}" for k, v in sorted(p["posture"].items())) if p["posture"] else "-"
            lines.append(f"| {pid} | {p['child_sets']} | {p['frames']} | {p['first_s']:.2f}-{p['last_s']:.2f} s | "
                         f"{zones_text} | {posture_text} |")
        if people:
            child = max(people, key=lambda k: people[k]["child_sets"])
            plots.time_pie(people[child]["zones"], title=f"Time per zone, person {child}",
                           path=run_dir / "pie_zones.png")
            figures = "![zones](pie_zones.png)"
            if people[child]["posture"]:
                plots.time_pie(people[child]["posture"], title=f"Sitting / standing, person {child}",
                               path=run_dir / "pie_posture.png")
                figures += " ![posture](pie_posture.png)"
            lines += ["", f"The child (person {child}, the most sets marked child):", "", figures]
    if session_dir is not None:
        lines += _rig_figure(run_dir, session_dir)
    report = run_dir / "report.md"
    report.write_text("\n".join(lines) + "\n")
    return report


def _rig_figure(run_dir: Path, session_dir: Union[str, Path]) -> List[str]:
    """The session's rig drawn by rigsense.draw.draw_rig into run_dir/rig.png; the report's lines."""
    from . import world

    try:
        session_rig = world.open_session(str(session_dir)).rig
    except Exception:  # the report goes on without the rig's figure
        return []
    import matplotlib.pyplot as plt

    from . import draw

    fig = draw.draw_rig(session_rig, title="The rig's sensors in the world frame", path=run_dir / "rig.png")
    plt.close(fig)
    return ["", "## The rig (rigsense.draw.draw_rig)", "",
            f"Each sensor's frustum in the world frame `{session_rig.world_frame}` (0.3 m deep, the image's "
            "top edge thicker), from the session's rig file:", "", "![rig](rig.png)"]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m rigsense.rig play-skeleton FILE ...``: an external tracker from a recording."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="python -m rigsense.rig",
                                     description="Tools around the rig runner (docs/runner.md).")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    play = commands.add_parser(
        "play-skeleton", help="play a recorded skeleton file into a runner's tracker source",
        description="Plays a UTKinect-Action3D joints file, a session folder or a session's skeleton.csv "
                    "into a runner's tracker source at recorded speed, as a live tracker would "
                    "(docs/runner.md, 'External body trackers').")
    play.add_argument("file", help="joints_sNN_eNN.txt, a session folder, or SESSION/SENSOR/skeleton.csv")
    play.add_argument("--publish", default="tcp://127.0.0.1:5570", help="PUB endpoint to bind (the source's uri)")
    play.add_argument("--sensor", default="kinect0", help="the rig's sensor id the bodies are seen by")
    play.add_argument("--from-sensor", default=None, help="a session's sensor to read (default: the first)")
    play.add_argument("--clock", default=None, help="also answer clock probes on this REP endpoint")
    play.add_argument("--speed", type=float, default=1.0, help="playback speed factor (default 1)")
    play.add_argument("--start-s", type=float, default=0.0, help="start this far into the recording")
    play.add_argument("--duration-s", type=float, default=None, help="play only this long")
    play.add_argument("--wait-s", type=float, default=10.0,
                      help="wait this long for a runner to subscribe first (0: do not wait)")
    play.add_argument("--quiet", action="store_true", help="no progress line")
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    if not args.speed > 0:
        parser.error(f"--speed must be positive, got {args.speed}")
    tty = sys.stderr.isatty() and not args.quiet

    def progress(done: int, total: int) -> None:
        if tty:
            print(f"\rsent {done}/{total}", end="", file=sys.stderr, flush=True)

    try:
        sent = play_skeleton(args.file, args.publish, args.sensor, args.speed, args.start_s, args.duration_s,
                             args.clock, args.wait_s, args.from_sensor, progress)
    except (ValueError, TimeoutError, OSError) as e:
        print(f"python -m rigsense.rig play-skeleton: {e}", file=sys.stderr)
        return 2
    if tty:
        print(file=sys.stderr)
    if not args.quiet:
        print(f"sent {sent} skeleton messages to {args.sensor} on {args.publish}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
