"""Scores what the runner made of the people in a simulated session (docs/world.md, "Scoring people").

``python -m rigsense.score_people SESSION RUN [--json]`` reads the runner's output folder RUN
(``primitives.jsonl``, written by ``rigsense-runner --output RUN``) and compares it with the
session's ground truth:

- ``/rigsense/people:o`` (function ``people``): per frame set, whether the person marked ``is_child``
  is within ``match_m`` (0.3 m) of the true child's torso (shoulder centre), how often the
  ``is_child`` id changes, and for each true person (the child; in a two-person session the
  therapist, from ``ground_truth/people``) the runner ids matched to it (minimum-cost assignment on
  the torso, within ``match_m``) and how often that id changes (identity switches, CLEAR MOT's
  definition: a matched id that differs from the person's previous matched id), per minute;
- every child-centred primitive the runner publishes (F1-F7, F9, F10, F12, F20, F23, F24 and the
  selected camera) scored against the child's ground truth as rigsense.score scores them
  (angles in degrees, positions in millimetres, states as accuracies), with the share of frame
  sets in which it was valid; ``primitives`` over every frame set, ``primitives_child_picked``
  over those whose ``is_child`` person is the true child (what is lost to the wrong child apart).

A one-person session (no ``ground_truth/people``) is scored the same way with the child alone,
which is the baseline the two-person figures are compared with.
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from .score import _Truth, _median
from .rig import people_of
from .world import open_session

__all__ = [
    "MATCH_M", "format_table", "score_child_primitives", "score_people",
]


MATCH_M = 0.3


def _truths(session) -> Dict[str, _Truth]:
    return {s.name[len("ground_truth/"):]: _Truth(s) for s in session.streams
            if s.kind == "log" and s.name.startswith("ground_truth/") and len(s) > 0}


def _read_messages(run_dir) -> List[dict]:
    path = Path(run_dir) / "primitives.jsonl"
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def _assign(true_torsos: List[np.ndarray], found: List[np.ndarray], gate: float) -> Dict[int, int]:
    """Minimum-cost assignment of true people to found ones within `gate`: the most pairs, then the
    smallest total distance (brute force over a handful of people)."""
    n, m = len(true_torsos), len(found)
    d = np.array([[np.linalg.norm(a - b) for b in found] for a in true_torsos]).reshape(n, m)
    best: Dict[int, int] = {}
    best_key = None
    for perm in itertools.permutations(list(range(m)) + [None] * n, n):
        pairs = {i: j for i, j in enumerate(perm) if j is not None and d[i, j] < gate}
        key = (-len(pairs), sum(d[i, j] for i, j in pairs.items()))
        if best_key is None or key < best_key:
            best, best_key = pairs, key
    return best


def _switches(ids: List[int]) -> int:
    return int(sum(1 for a, b in zip(ids[:-1], ids[1:]) if a != b))


def _angle_deg(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b)), a.dot(b))))


def score_people(session_dir, run_dir, match_m: float = MATCH_M) -> Dict[str, object]:
    """The people and child-centred metrics of the runner's output `run_dir` on `session_dir`."""
    session = open_session(str(session_dir))
    truth = _truths(session)
    if "getBodyPose" not in truth:
        raise ValueError(f"session_dir: {session_dir} has no ground_truth/getBodyPose to score against")
    messages = _read_messages(run_dir)
    by_function: Dict[str, List[dict]] = {}
    for m in messages:
        by_function.setdefault(m["function"], []).append(m)
    out: Dict[str, object] = {"session": session.name, "run": str(run_dir)}
    out.update(_score_people_messages(truth, by_function.get("people", []), match_m))
    out["primitives"] = _score_child_primitives(session, truth, by_function)
    # The same, on the frame sets whose is_child person is the true child only: what the
    # primitives lose to the wrong person being the child, apart from the rest (faces, occlusion).
    out["child_picked_times"] = out.pop("_picked_times")
    out["primitives_child_picked"] = _score_child_primitives(session, truth,
                                                             _at_times(by_function, out["child_picked_times"]))
    return out


def _at_times(by_function, times):
    keep = {round(float(t), 6) for t in times}
    return {f: [m for m in ms if round(m["timestamp_s"], 6) in keep] for f, ms in by_function.items()}


def score_child_primitives(session_dir, run_dir, times=None) -> Dict[str, Dict[str, object]]:
    """The child-centred primitives of `run_dir` on `session_dir` alone, on the frame sets at `times`
    (seconds, as people:o stamps them) when given: the one-person baseline on the frame sets where a
    two-person run picked the child right (their script times are the same)."""
    session = open_session(str(session_dir))
    by_function: Dict[str, List[dict]] = {}
    for m in _read_messages(run_dir):
        by_function.setdefault(m["function"], []).append(m)
    if times is not None:
        by_function = _at_times(by_function, times)
    return _score_child_primitives(session, _truths(session), by_function)


def _true_people(truth, t) -> Dict[str, np.ndarray]:
    """Each true person's torso (shoulder centre) at t."""
    if "people" in truth:
        gt = truth["people"]
        row = gt.at([t])[0]
        return {name: gt.values[row, [gt.columns.index(f"{name}_torso_{c}") for c in ("x_m", "y_m", "z_m")]]
                for name in ("child", "therapist")}
    gt = truth["getBodyPose"]
    return {"child": gt.values[gt.at([t])[0], :3]}


def _score_people_messages(truth, messages, match_m) -> Dict[str, object]:
    out: Dict[str, object] = {"people_frame_sets": len(messages), "_picked_times": []}
    if not messages:
        out["child_picked_fraction"] = None
        return out
    times = np.array([m["timestamp_s"] for m in messages])
    minutes = max(float(times[-1] - times[0]) + float(np.median(np.diff(times)) if len(times) > 1 else 0.0),
                  1e-9) / 60.0
    picked, marked, child_ids, child_errors, child_hidden = [], [], [], [], []
    counts = []
    matched_ids: Dict[str, List[int]] = {}
    matched_frames: Dict[str, int] = {}
    for m in messages:
        people = people_of(m) if m["state"] == 1 else []
        counts.append(len(people))
        true = _true_people(truth, m["timestamp_s"])
        names = list(true)
        children = [p for p in people if p["is_child"]]
        child = children[0] if children else None
        marked.append(child is not None)
        child_hidden.append(child is not None and child["unseen_s"] > 0)
        ok = child is not None and np.linalg.norm(child["torso_in_world"] - true["child"]) < match_m
        picked.append(bool(ok))
        if ok:
            out["_picked_times"].append(round(m["timestamp_s"], 6))
        if child is not None:
            child_ids.append(child["id"])
            child_errors.append(100 * np.linalg.norm(child["torso_in_world"] - true["child"]))
        assignment = _assign([true[n] for n in names], [p["torso_in_world"] for p in people], match_m)
        for i, name in enumerate(names):
            matched_ids.setdefault(name, [])
            matched_frames.setdefault(name, 0)
            if i in assignment:
                matched_ids[name].append(people[assignment[i]]["id"])
                matched_frames[name] += 1
    out["child_picked_fraction"] = float(np.mean(picked))
    out["child_marked_fraction"] = float(np.mean(marked))
    out["child_picked_fraction_of_marked"] = (float(np.sum(picked) / np.sum(marked)) if np.any(marked) else None)
    # Sets whose child is marked while no sensor sees it (kept where it was last seen).
    out["child_marked_hidden_fraction"] = float(np.mean(child_hidden))
    out["child_torso_error_cm_median"] = _median(child_errors)
    out["child_id_changes"] = _switches(child_ids)
    out["child_id_changes_per_minute"] = _switches(child_ids) / minutes
    out["minutes"] = minutes
    out["people_count_histogram"] = {str(k): int(v) for k, v in zip(*np.unique(counts, return_counts=True))}
    for name in matched_ids:
        ids = matched_ids[name]
        out[f"{name}_identity_switches"] = _switches(ids)
        out[f"{name}_identity_switches_per_minute"] = _switches(ids) / minutes
        out[f"{name}_matched_fraction"] = matched_frames[name] / len(messages)
        out[f"{name}_ids"] = sorted(set(ids))
    return out


def _cam_ids(rig) -> Dict[str, int]:
    """camID of each camera as the runner publishes it (docs/runner.md): report 001's code, the rig
    file's cam_id, else the camera's place among the rig's cameras in file order."""
    out, place = {}, 0
    for sensor in rig.sensors:
        if sensor.kind != "camera":
            continue
        cam_id = getattr(sensor, "cam_id", None)
        out[sensor.id] = int(cam_id) if cam_id is not None else place
        place += 1
    return out


def _score_child_primitives(session, truth, by_function) -> Dict[str, Dict[str, object]]:
    """Per child-centred primitive: its error (or accuracy), the frame sets scored, the share valid."""
    out: Dict[str, Dict[str, object]] = {}

    def messages(function):
        return by_function.get(function, [])

    def row(name, m):
        gt = truth[name]
        return gt.values[gt.at([m["timestamp_s"]])[0]]

    def distance_mm(function, truth_name, columns, vector_slice=slice(0, 3), every=1):
        if truth_name not in truth:
            return
        errors, valid = [], 0
        for m in messages(function):
            if m["state"] != 1 or len(m["vector"]) < vector_slice.stop:
                continue
            valid += 1
            v = np.asarray(m["vector"][vector_slice], float).reshape(-1, 3)
            e = row(truth_name, m)[columns].reshape(-1, 3)
            errors.extend(1000 * np.linalg.norm(v - e, axis=1))
        n = len(messages(function))
        out[function] = {"metric": "error_mm_median", "value": _median(errors), "valid_fraction": valid / n if n else None,
                         "frame_sets": n}

    def angle(function, truth_name):
        if truth_name not in truth:
            return
        errors, valid = [], 0
        for m in messages(function):
            if m["state"] != 1 or len(m["vector"]) < 3:
                continue
            valid += 1
            errors.append(_angle_deg(m["vector"][:3], row(truth_name, m)[:3]))
        n = len(messages(function))
        # The mean too: an error whose frames fall in two groups (F12: ~6 deg from the front cameras,
        # ~14 from the right one) has its median in the gap, where a small change in the mix moves it
        # by degrees; the mean moves with the errors.
        out[function] = {"metric": "error_deg_median", "value": _median(errors), "valid_fraction": valid / n if n else None,
                         "frame_sets": n, "mean": float(np.mean(errors)) if errors else None}

    def accuracy(function, truth_name, decide):
        if truth_name not in truth:
            return
        hits, valid = [], 0
        for m in messages(function):
            valid += int(m["state"] == 1)
            hits.append(bool(decide(m, row(truth_name, m))))
        n = len(hits)
        out[function] = {"metric": "accuracy", "value": float(np.mean(hits)) if hits else None,
                         "valid_fraction": valid / n if n else None, "frame_sets": n}

    code = _cam_ids(session.rig)
    accuracy("selectedCamera", "selectedCamera",
             lambda m, r: m["state"] == 1 and m["vector"] and int(m["vector"][0]) == code.get(f"camera{int(r[0])}"))
    accuracy("checkMutualGaze", "checkMutualGaze",
             lambda m, r: (bool(m["vector"]) and m["vector"][0] > 0.5) == (r[0] > 0.5))
    # F2: elevations always, azimuths above 30 deg of elevation (rigsense.score's rule).
    if "getArmAngle" in truth:
        errors, valid = [], 0
        for m in messages("getArmAngle"):
            if m["state"] != 1 or len(m["vector"]) < 4:
                continue
            valid += 1
            expected = row("getArmAngle", m)[:4]
            e = np.abs((np.asarray(m["vector"][:4]) - expected + 180) % 360 - 180)
            e[1] = e[1] if expected[0] > 30 else np.nan
            e[3] = e[3] if expected[2] > 30 else np.nan
            errors.extend(e)
        n = len(messages("getArmAngle"))
        out["getArmAngle"] = {"metric": "error_deg_median", "value": _median(errors),
                              "valid_fraction": valid / n if n else None, "frame_sets": n}
    distance_mm("getBody", "getBody", slice(0, 3))
    distance_mm("getBodyPose", "getBodyPose", slice(0, 30), slice(0, 30))
    angle("getEyeGaze", "getEyeGaze")
    distance_mm("getEyes", "getEyes", slice(0, 6), slice(0, 6))
    distance_mm("getFaces", "getHead", slice(0, 3), slice(1, 4))   # F7: the child's head first
    distance_mm("getHands", "getHands", slice(0, 6), slice(0, 6))
    distance_mm("getHead", "getHead", slice(0, 3))
    angle("getHeadGaze2", "getHeadGaze")                            # F12: the head direction
    accuracy("identifyTrajectory", "identifyTrajectory",
             lambda m, r: (bool(m["vector"]) and m["vector"][0] > 0.5) == (r[0] > 0.5))
    distance_mm("trackFace", "trackFace", slice(0, 3))
    distance_mm("trackHand", "trackHand", slice(3, 6))             # F24: the right hand
    return out


def format_table(metrics: Dict[str, object]) -> str:
    lines = []
    for key, value in metrics.items():
        if key.startswith("primitives") or key == "child_picked_times":
            continue
        text = f"{value:.3f}" if isinstance(value, float) else str(value)
        lines.append(f"{key:44s} {text}")
    lines.append(f"{'primitive':22s} {'metric':18s} {'value':>9s} {'valid':>6s} {'sets':>5s}")
    for name, p in metrics.get("primitives", {}).items():
        value = "null" if p["value"] is None else f"{p['value']:.3f}"
        valid = "null" if p["valid_fraction"] is None else f"{p['valid_fraction']:.3f}"
        lines.append(f"{name:22s} {p['metric']:18s} {value:>9s} {valid:>6s} {p['frame_sets']:5d}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rigsense.score_people",
                                     description="Score the runner's people and child-centred primitives "
                                                 "against a simulated session's ground truth (docs/world.md).")
    parser.add_argument("session", help="the session folder (python -m rigsense.sim)")
    parser.add_argument("run", help="the runner's --output folder (primitives.jsonl)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--match-m", type=float, default=MATCH_M)
    args = parser.parse_args(argv)
    try:
        metrics = score_people(args.session, args.run, args.match_m)
    except (ValueError, OSError) as e:
        print(f"rigsense.score_people: {e}", file=sys.stderr)
        return 2
    print(json.dumps(metrics) if args.json else format_table(metrics))
    return 0


if __name__ == "__main__":
    sys.exit(main())
