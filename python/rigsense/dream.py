"""rigsense.dream: the Open DREAM Dataset's session files, read, written and analysed (issue 27 part 3).

A DREAM session file (schema dream.1.1.json, Billing 2019) is one JSON object: metadata (``$id``,
``date``, ``condition``, ``participant``, ``ados``, ``task``), ``frame_rate`` and, per sample k (at
k / frame_rate s, there are no timestamps), a 10-joint upper-body skeleton in **millimetres** and
two heading vectors (``head_gaze``, ``eye_gaze``, components in [-1, 1]); ``null`` marks a missing
sample. docs/dream.md describes the format, the commands and the measured figures.

Frames and units. DREAM's positions are millimetres in the rig's common frame whose origin is
Kinect0; rigsense's world is Kinect0's skeleton space (docs/world.md: x to the child's right, y up,
z from the Kinect towards the child), in metres. ``frame="dream"`` (the default) takes DREAM's
frame to be **Kinect0's colour camera** (OpenCV: x right, y down, z forward), so
``x_dream = diag(-1, -1, 1) x_world * 1000``, because: DREAM's rig was calibrated with OpenCV
against Kinect0's colour camera (Kinect0color_KMatDMat), and read in that frame the published
side cameras sit where report 001 Table 5.1 has them, below Kinect0, and ObjectFile.xml's
RobotHead (0, -140, 130) mm is 14 cm above and 13 cm in front of it; the runner's DREAM layout
(issue 27 part 2, docs/primitives.md) and rigsense.geometry's DREAM rig import (part 1) use the
same frame, so a file written here and the runner's DREAM-layout messages agree. The dataset
does not state its axes (../shared/data/dream/README.txt): ``frame="world"`` reads and writes
rigsense's axes unchanged (only mm <-> m), the reading that the Kinect SDK's own skeleton space
would give. Heading vectors get the same rotation (no unit). Left and right are the child's.

- :func:`read` -> :class:`DreamSession` (metres, NaN for nulls); bad input raises
  :class:`DreamFormatError` (a ``ValueError``) naming the file and the field.
- :func:`write` -> a dream.1.1 file from a :class:`DreamSession`, a rigsense session folder (the
  runner's recording or the simulator's output, docs/session-format.md) or a runner's output
  folder (``primitives.jsonl``); :func:`from_rigsense` is the conversion alone.
- :func:`to_rigsense_session` -> a rigsense session folder (Kinect0's skeleton stream and the gaze
  logs) that ``rigsense.world.open_session`` reads.
- :func:`analyse`, :func:`report` -> the body analytics of ``rigsense.body`` on a session and a
  markdown report with the thesis's plots; ``python -m rigsense.dream export|import|report``.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import warnings
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

__all__ = [
    "DreamFormatError", "DreamSession", "JOINTS", "JOINT_ALIASES", "SCHEMA_1_1_ID", "DEFAULT_MAX_BYTES", "FRAMES",
    "DEFAULT_ROBOT_HEAD_MM", "DEFAULT_GAZE_RADIUS_MM",
    "read", "write", "from_rigsense", "to_rigsense_session", "read_object_file", "gaze_at_robot",
    "arms_extended", "analyse", "report",
]

SCHEMA_1_1_ID = "http://dream2020.eu/data/specification/dream.1.1.json"
# A 5 min session is about 2.4 MB (256 MiB: some 9 hours at 25 Hz; parsed, about 5x that in memory). Larger files are
# refused before they are read (pass max_bytes to read one anyway).
DEFAULT_MAX_BYTES = 256 * 1024 * 1024
# ObjectFile.xml of DREAM's rig (../shared/data/dream/calibration): RobotHead, GazeRadius (mm).
DEFAULT_ROBOT_HEAD_MM = (0.0, -140.0, 130.0)
DEFAULT_GAZE_RADIUS_MM = 200.0
# The axes of a DREAM file: "dream" = Kinect0's colour camera, diag(-1, -1, 1) from rigsense's
# world (the module's docstring says why); "world" = rigsense's world axes.
FRAMES = ("dream", "world")
_FLIP = np.array([-1.0, -1.0, 1.0])


def _axes(frame: str) -> np.ndarray:
    """The diagonal taking rigsense's world axes to a file's (its own inverse)."""
    if frame not in FRAMES:
        raise ValueError(f"frame: must be 'dream' (Kinect0's colour camera) or 'world', got {frame!r}")
    return _FLIP if frame == "dream" else np.ones(3)

# The schema's joint names (its spelling, "sholder"), in the schema's order, and the rigsense
# upper-body joint each one is (rigsense.world.JOINT_NAMES / body.joint_names('upper_body') order).
JOINTS = ("head", "sholder_center", "sholder_left", "sholder_right", "elbow_left", "elbow_right",
          "wrist_left", "wrist_right", "hand_left", "hand_right")
_RIGSENSE = ("shoulder_centre", "head", "left_shoulder", "left_elbow", "left_wrist", "left_hand",
             "right_shoulder", "right_elbow", "right_wrist", "right_hand")
_KINECT = ("ShoulderCenter", "Head", "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
           "ShoulderRight", "ElbowRight", "WristRight", "HandRight")
_DREAM_OF_RIGSENSE = ("sholder_center", "head", "sholder_left", "elbow_left", "wrist_left", "hand_left",
                      "sholder_right", "elbow_right", "wrist_right", "hand_right")


def _aliases() -> Dict[str, str]:
    out = {}
    for dream, ours, kinect in zip(_DREAM_OF_RIGSENSE, _RIGSENSE, _KINECT):
        for name in (dream, dream.replace("sholder", "shoulder"), dream.replace("sholder", "shoulder") + "e",
                     dream.replace("sholder_center", "shoulder_centre"), ours, kinect):
            out[name] = dream
    return out


# Every accepted spelling -> the schema's name: "shoulder_center", "shoulder_centre",
# "left_shoulder", "ShoulderLeft" ... all name "sholder_center" / "sholder_left".
JOINT_ALIASES = _aliases()


class DreamFormatError(ValueError):
    """A DREAM file (or object) that cannot be read as a session: ``file``, ``field`` and why."""

    def __init__(self, file, field: Optional[str], message: str):
        self.file, self.field = (str(file) if file is not None else None), field
        where = ": ".join(p for p in (self.file, field) if p)
        super().__init__(f"{where}: {message}" if where else message)


class _JointDict(dict):
    """A dict keyed by the schema's joint names that also answers every name of JOINT_ALIASES."""

    def __getitem__(self, key):
        return dict.__getitem__(self, JOINT_ALIASES.get(key, key))

    def __contains__(self, key):
        return dict.__contains__(self, JOINT_ALIASES.get(key, key))

    def get(self, key, default=None):
        return dict.get(self, JOINT_ALIASES.get(key, key), default)


def _quote(value, limit: int = 40) -> str:
    """A short, printable description of a JSON value for an error message."""
    text = repr(value)
    text = "".join(c if c.isprintable() else f"\\x{ord(c) & 0xFF:02x}" for c in text)
    if len(text) > limit:
        text = text[:limit] + "..."
    kind = {str: "string", bool: "boolean", dict: "object", list: "array", type(None): "null"}.get(type(value), type(value).__name__)
    return f"{kind} {text}" if kind not in ("object", "array") else kind


class DreamSession:
    """One DREAM session in rigsense's units: metres, seconds, NaN for a missing sample.

    Attributes
    ----------
    frame_rate : samples per second (sample k at ``k / frame_rate`` s)
    skeleton : {joint: (N, 3) float64 metres in rigsense's world frame}, keyed by the schema's names (``"sholder_center"``)
        and answering every spelling of :data:`JOINT_ALIASES` (``"shoulder_center"``, ``"left_shoulder"``)
    confidence : {joint: (N,) float64} as the file gives it (NaN for null)
    head_gaze, eye_gaze : (N, 3) float64 heading vectors in the world frame (NaN rows for nulls)
    metadata : every top-level field but the data (``$id``, ``$schema``, ``date``, ``condition``,
        ``participant``, ``ados``, ``task``, ...), as given
    issues : what the reader skipped or changed (non-strict reading, partial samples)
    path : the file read, or None
    frame : the axes of the file it came from or goes to ("dream" or "world", :data:`FRAMES`);
        the arrays are always in rigsense's world. :func:`analyse` reads the robot head's
        position (ObjectFile.xml's numbers) in it.
    """

    def __init__(self, frame_rate: float, skeleton: Dict[str, np.ndarray], head_gaze, eye_gaze,
                 confidence: Optional[Dict[str, np.ndarray]] = None, metadata: Optional[dict] = None,
                 path=None, issues: Sequence[str] = (), frame: str = "dream"):
        _axes(frame)
        self.frame = frame
        frame_rate = float(frame_rate)
        if not (math.isfinite(frame_rate) and frame_rate > 0):
            raise ValueError(f"frame_rate: must be a finite number > 0, got {frame_rate}")
        self.frame_rate = frame_rate
        joints = _JointDict()
        for name, array in dict(skeleton).items():
            if name not in JOINT_ALIASES:
                raise ValueError(f"skeleton: unknown joint {name!r} (the schema's are {', '.join(JOINTS)})")
            joints[JOINT_ALIASES[name]] = np.asarray(array, dtype=np.float64)
        missing = [j for j in JOINTS if j not in joints]
        if missing:
            raise ValueError(f"skeleton: missing joints {missing}")
        n = joints["head"].shape[0] if joints["head"].ndim == 2 else -1
        for name in JOINTS:
            if joints[name].shape != (n, 3):
                raise ValueError(f"skeleton[{name!r}]: must be (N, 3) with N = {n}, got shape {joints[name].shape}")
        self.skeleton = joints
        conf = _JointDict()
        for name, array in dict(confidence or {}).items():
            conf[JOINT_ALIASES.get(name, name)] = np.asarray(array, dtype=np.float64).reshape(-1)
        for name in JOINTS:
            if name not in conf:
                conf[name] = np.where(np.all(np.isfinite(joints[name]), axis=1), 1.0, 0.0)
            if conf[name].shape != (n,):
                raise ValueError(f"confidence[{name!r}]: must be (N,) with N = {n}, got shape {conf[name].shape}")
        self.confidence = conf
        self.head_gaze = np.asarray(head_gaze, dtype=np.float64)
        self.eye_gaze = np.asarray(eye_gaze, dtype=np.float64)
        for field in ("head_gaze", "eye_gaze"):
            if getattr(self, field).shape != (n, 3):
                raise ValueError(f"{field}: must be (N, 3) with N = {n}, got shape {getattr(self, field).shape}")
        self.metadata = dict(metadata or {})
        self.path = None if path is None else str(path)
        self.issues = list(issues)

    def __len__(self) -> int:
        return self.skeleton["head"].shape[0]

    def __repr__(self) -> str:
        return (f"DreamSession({self.id!r}, {len(self)} samples at {self.frame_rate:g} Hz, "
                f"{len(self) / self.frame_rate:.1f} s)")

    @property
    def times_s(self) -> np.ndarray:
        """(N,) seconds: sample k at k / frame_rate."""
        return np.arange(len(self), dtype=np.float64) / self.frame_rate

    @property
    def duration_s(self) -> float:
        return len(self) / self.frame_rate

    id = property(lambda self: self.metadata.get("$id"), doc="``$id`` (the file name in the dataset)")
    schema = property(lambda self: self.metadata.get("$schema"), doc="``$schema``")
    date = property(lambda self: self.metadata.get("date"), doc="``date`` (ISO date-time string, as given)")
    condition = property(lambda self: self.metadata.get("condition"), doc="``condition``: RET (robot) / SHT (human)")
    participant = property(lambda self: self.metadata.get("participant"), doc="``participant`` {id, gender, ageInMonths}")
    ados = property(lambda self: self.metadata.get("ados"), doc="``ados`` {preTest, postTest}")
    task = property(lambda self: self.metadata.get("task"),
                    doc="``task`` as given: a string in 1.1 (\"TT\"), an object in 1.2 ({ability, ...})")

    def joints(self) -> np.ndarray:
        """(N, 10, 3) metres in rigsense's upper-body order (``rigsense.body`` joint set ``'upper_body'``)."""
        return np.stack([self.skeleton[name] for name in _DREAM_OF_RIGSENSE], axis=1)


# --------------------------------------------------------------------------------------------------
# Reading

_NUMBER_TYPES = frozenset((int, float, type(None)))


def _reject_constant(name):
    raise ValueError(f"{name} is not JSON (only finite numbers or null)")


def _numbers(values, file, field: str, lo: Optional[float] = None, hi: Optional[float] = None) -> np.ndarray:
    """A JSON array of numbers or nulls -> float64 with NaN for null; anything else names the index."""
    if not isinstance(values, list):
        raise DreamFormatError(file, field, f"must be an array of numbers or null, got {_quote(values)}")
    if not set(map(type, values)) <= _NUMBER_TYPES:
        for i, v in enumerate(values):
            if type(v) not in _NUMBER_TYPES:
                raise DreamFormatError(file, f"{field}[{i}]", f"must be a number or null, got {_quote(v)}")
    try:
        array = np.array(values, dtype=np.float64)
    except OverflowError:
        array = np.array([v if v is None or abs(v) < 1e308 else math.inf for v in values], dtype=np.float64)
    bad = np.isinf(array)
    if lo is not None:
        bad |= array < lo
    if hi is not None:
        bad |= array > hi
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        limits = "" if lo is None else f" in [{lo:g}, {hi:g}]"
        raise DreamFormatError(file, f"{field}[{i}]", f"must be a finite number{limits} or null, got {_quote(values[i])}")
    return array


def _object(doc, file, field: str) -> dict:
    if not isinstance(doc, dict):
        raise DreamFormatError(file, field, f"must be an object, got {_quote(doc)}")
    return doc


def _member(doc: dict, key: str, file, field: str):
    if key not in doc:
        raise DreamFormatError(file, f"{field}.{key}" if field else key, "missing (required by dream.1.1.json)")
    return doc[key]


def read(path, max_bytes: int = DEFAULT_MAX_BYTES, strict: bool = True, frame: str = "dream") -> DreamSession:
    """Reads a DREAM session file (schema 1.0, 1.1 or 1.2) into a :class:`DreamSession`.

    Positions become metres (mm / 1000) in rigsense's world frame: with ``frame="dream"`` (the
    default) the file's axes are Kinect0's colour camera, x and y negated; with ``"world"`` they
    are kept (the module's docstring says why). Headings get the same axes. A null
    coordinate, and every coordinate of a sample where one of x, y, z is null, becomes NaN (a
    partial position is no position: counted in ``issues``); heading vectors are kept as given
    (NaN for null), checked to lie in [-1, 1] as the schema says.

    Parameters
    ----------
    path : the JSON file
    max_bytes : larger files are refused before they are read (:data:`DEFAULT_MAX_BYTES`, 256 MiB)
    strict : True (default): arrays of unequal length, or a missing ``head_gaze`` / ``eye_gaze``,
        are errors. False: every array is cut to the shortest and a missing gaze is all NaN, each
        said in ``issues``.

    Raises
    ------
    DreamFormatError (a ValueError)
        not UTF-8, not JSON, a missing or mistyped field, a string / boolean / non-finite value
        where a number belongs, unequal lengths (strict), a file over ``max_bytes``; the message
        names the file and the field (``skeleton.head.x[12]``).
    OSError
        the file cannot be opened.
    """
    axes = _axes(frame)
    path = Path(path)
    size = path.stat().st_size
    if size > max_bytes:
        raise DreamFormatError(path, None, f"{size} bytes is more than max_bytes={max_bytes} "
                               "(refused before reading; pass a larger max_bytes to read it)")
    data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise DreamFormatError(path, None, f"not UTF-8 text (byte {e.start}): not a DREAM JSON file") from None
    try:
        doc = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as e:
        raise DreamFormatError(path, None, f"not JSON: {e.msg} at line {e.lineno} column {e.colno}") from None
    except ValueError as e:
        raise DreamFormatError(path, None, f"not JSON: {e}") from None
    except RecursionError:
        raise DreamFormatError(path, None, "not a DREAM file: JSON nested too deeply") from None
    return _from_document(doc, path, strict, frame, axes)


def _from_document(doc, file, strict: bool, frame: str, axes: np.ndarray) -> DreamSession:
    doc = _object(doc, file, "(top level)")
    issues: List[str] = []
    rate = _member(doc, "frame_rate", file, "")
    if type(rate) not in (int, float) or not math.isfinite(rate) or rate <= 0:
        raise DreamFormatError(file, "frame_rate", f"must be a finite number > 0, got {_quote(rate)}")
    skeleton_doc = _object(_member(doc, "skeleton", file, ""), file, "skeleton")
    arrays: Dict[str, np.ndarray] = {}   # "skeleton.head.x" -> values
    for joint in JOINTS:
        key = joint
        if joint not in skeleton_doc:   # a file that spells it right
            key = next((k for k in skeleton_doc if JOINT_ALIASES.get(k) == joint), joint)
        entry = _object(_member(skeleton_doc, key, file, "skeleton"), file, f"skeleton.{key}")
        for axis in ("x", "y", "z", "confidence"):
            arrays[f"skeleton.{joint}.{axis}"] = _numbers(_member(entry, axis, file, f"skeleton.{key}"),
                                                          file, f"skeleton.{key}.{axis}")
    for gaze in ("head_gaze", "eye_gaze"):
        if gaze not in doc and not strict:
            issues.append(f"{gaze}: missing; all NaN")
            continue
        entry = _object(_member(doc, gaze, file, ""), file, gaze)
        for axis in ("rx", "ry", "rz"):
            arrays[f"{gaze}.{axis}"] = _numbers(_member(entry, axis, file, gaze), file, f"{gaze}.{axis}", -1.0, 1.0)
    lengths = {field: a.shape[0] for field, a in arrays.items()}
    n = lengths["skeleton.head.x"]
    unequal = {field: m for field, m in lengths.items() if m != n}
    if unequal:
        field, m = next(iter(unequal.items()))
        if strict:
            raise DreamFormatError(file, field, f"has {m} samples, skeleton.head.x has {n} (arrays of unequal "
                                   "length; read(..., strict=False) cuts them to the shortest)")
        n = min(lengths.values())
        issues.append(f"arrays of unequal length ({len(unequal)} differ from skeleton.head.x); cut to {n} samples")
    skeleton, confidence = {}, {}
    partial = 0
    for joint in JOINTS:
        xyz = np.stack([arrays[f"skeleton.{joint}.{a}"][:n] for a in ("x", "y", "z")], axis=1) * (axes / 1000.0)
        holes = np.isnan(xyz)
        some = holes.any(axis=1) & ~holes.all(axis=1)
        if some.any():
            partial += int(some.sum())
            xyz[some] = np.nan
        skeleton[joint] = xyz
        confidence[joint] = arrays[f"skeleton.{joint}.confidence"][:n]
    if partial:
        issues.append(f"{partial} joint samples with some of x, y, z null: set to NaN")
    gazes = {}
    for gaze in ("head_gaze", "eye_gaze"):
        if f"{gaze}.rx" in arrays:
            g = np.stack([arrays[f"{gaze}.{a}"][:n] for a in ("rx", "ry", "rz")], axis=1) * axes
            g[np.isnan(g).any(axis=1)] = np.nan
        else:
            g = np.full((n, 3), np.nan)
        gazes[gaze] = g
    metadata = {k: v for k, v in doc.items() if k not in ("skeleton", "head_gaze", "eye_gaze", "frame_rate")}
    return DreamSession(float(rate), skeleton, gazes["head_gaze"], gazes["eye_gaze"], confidence, metadata,
                        path=file, issues=issues, frame=frame)


# --------------------------------------------------------------------------------------------------
# Writing

def _check_metadata(meta: dict) -> dict:
    """The metadata as dream.1.1.json wants it; ValueError naming the field otherwise."""
    out = dict(meta)
    participant = out.get("participant", {"id": 0})
    if not isinstance(participant, dict):
        raise ValueError(f"metadata: participant must be an object, got {_quote(participant)}")
    participant = dict(participant)
    participant.setdefault("id", 0)
    if type(participant["id"]) is not int:
        raise ValueError(f"metadata: participant.id must be an integer, got {_quote(participant['id'])}")
    if participant.get("gender") not in (None, "male", "female"):
        raise ValueError(f"metadata: participant.gender must be 'male', 'female' or null, got {_quote(participant['gender'])}")
    age = participant.get("ageInMonths")
    if age is not None and (type(age) not in (int, float) or not math.isfinite(age) or age < 0):
        raise ValueError(f"metadata: participant.ageInMonths must be a number >= 0 or null, got {_quote(age)}")
    out["participant"] = participant
    condition = out.get("condition")
    if condition is not None and not isinstance(condition, str):
        raise ValueError(f"metadata: condition must be a string or null, got {_quote(condition)}")
    out["condition"] = condition
    task = out.get("task", "")
    if isinstance(task, dict):   # 1.2's task object: 1.1 wants a string; the object is kept beside it
        out["task_object"] = task
        task = task.get("ability", "")
    if not isinstance(task, str):
        raise ValueError(f"metadata: task must be a string (1.1) or an object with 'ability' (1.2), got {_quote(task)}")
    out["task"] = task
    if "date" in out and not isinstance(out["date"], str):
        raise ValueError(f"metadata: date must be an ISO date-time string, got {_quote(out['date'])}")
    if "ados" in out:
        ados = out["ados"]
        if not isinstance(ados, dict):
            raise ValueError(f"metadata: ados must be an object, got {_quote(ados)}")
        for test in ("preTest", "postTest"):
            if test not in ados:
                continue
            scores = ados[test]
            if not isinstance(scores, dict):
                raise ValueError(f"metadata: ados.{test} must be an object, got {_quote(scores)}")
            for key in ("protocol", "total", "module"):
                if key not in scores:
                    raise ValueError(f"metadata: ados.{test}.{key} is missing (required by dream.1.1.json)")
            if not isinstance(scores["protocol"], str):
                raise ValueError(f"metadata: ados.{test}.protocol must be a string, got {_quote(scores['protocol'])}")
            for key, value in scores.items():
                if key != "protocol" and key in ("total", "module", "communication", "interaction", "play",
                                                 "stereotype", "socialCommunicationQuestionnaire") \
                        and (type(value) not in (int, float) or not math.isfinite(value)):
                    raise ValueError(f"metadata: ados.{test}.{key} must be a number, got {_quote(value)}")
    return out


def _json_list(values: np.ndarray, decimals: int) -> list:
    rounded = np.round(np.asarray(values, dtype=np.float64), decimals)
    out = rounded.tolist()
    for i in np.flatnonzero(~np.isfinite(rounded)):
        out[i] = None
    return out


def _unit_rows(gaze: np.ndarray) -> np.ndarray:
    """Rows with a component outside [-1, 1] scaled to unit length (the schema's range); others kept."""
    g = np.array(gaze, dtype=np.float64)
    over = np.nanmax(np.abs(g), axis=1, initial=0.0) > 1.0
    if over.any():
        g[over] /= np.linalg.norm(g[over], axis=1, keepdims=True)
    return g


def write(obj, path, metadata: Optional[dict] = None, decimals_mm: int = 2, frame: Optional[str] = None) -> Path:
    """Writes a dream.1.1 session file; returns its path.

    Parameters
    ----------
    obj : a :class:`DreamSession`, a DREAM file (rewritten as 1.1), or a folder: a rigsense session (``session.json``: Kinect0's
        skeleton stream, gaze from its logs) or a runner's output (``primitives.jsonl``); see
        :func:`from_rigsense`
    path : the file to write (written to a temporary name, then renamed)
    metadata : fields that replace the session's (``participant``, ``condition``, ``task``, ``date``,
        ``ados``, ``$id``...). Defaults where the schema requires a field and none is given:
        ``participant {"id": 0}`` (0 = unknown), ``condition null``, ``task ""``; ``$id`` the file
        name (the dataset's rule) unless ``metadata`` gives one, ``$schema`` dream.1.1's id. A 1.2 ``task`` object is written as its ``ability`` string,
        the object kept in ``task_object``.
    decimals_mm : decimals of the millimetres (2: 0.005 mm); heading components get 6
    frame : the file's axes, "dream" (Kinect0's colour camera: x and y of rigsense's world negated)
        or "world"; default the session's ``frame`` ("dream" for a folder)

    Raises
    ------
    ValueError
        metadata of the wrong type (naming the field), a folder that is not a session.
    """
    if isinstance(obj, DreamSession):
        session = obj
    elif Path(obj).is_file():   # a DREAM file: rewritten as 1.1
        session = read(obj)
    else:
        session = from_rigsense(obj)
    axes = _axes(frame if frame is not None else session.frame)
    path = Path(path)
    meta = dict(session.metadata)
    meta.update(dict(metadata or {}))
    meta["$schema"] = SCHEMA_1_1_ID
    meta["$id"] = (metadata or {}).get("$id", path.name)
    meta = _check_metadata(meta)
    doc = {k: meta[k] for k in ("$id", "$schema") if k in meta}
    doc.update({k: v for k, v in meta.items() if k not in doc})
    doc["frame_rate"] = float(session.frame_rate)
    skeleton = {}
    for joint in JOINTS:
        xyz = session.skeleton[joint] * (axes * 1000.0)
        skeleton[joint] = {"x": _json_list(xyz[:, 0], decimals_mm), "y": _json_list(xyz[:, 1], decimals_mm),
                           "z": _json_list(xyz[:, 2], decimals_mm),
                           "confidence": _json_list(session.confidence[joint], 6)}
    doc["skeleton"] = skeleton
    for field in ("head_gaze", "eye_gaze"):
        g = _unit_rows(getattr(session, field)) * axes
        doc[field] = {"rx": _json_list(g[:, 0], 6), "ry": _json_list(g[:, 1], 6), "rz": _json_list(g[:, 2], 6)}
    text = json.dumps(doc, separators=(",", ":"), allow_nan=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


# --------------------------------------------------------------------------------------------------
# rigsense sessions <-> DREAM

def _grid(times: np.ndarray, frame_rate: Optional[float]):
    times = np.asarray(times, dtype=np.float64)
    if frame_rate is None:
        steps = np.diff(times)
        steps = steps[steps > 0]
        if steps.size == 0:
            raise ValueError("frame_rate: cannot be told from fewer than two samples; pass frame_rate")
        frame_rate = float(f"{1.0 / np.median(steps):.6g}")
    count = int(round((times[-1] - times[0]) * frame_rate)) + 1
    return frame_rate, times[0] + np.arange(count) / frame_rate


def _nearest(times: np.ndarray, grid: np.ndarray, frame_rate: float) -> np.ndarray:
    """Per grid instant, the index of the sample within half a period (-1: none)."""
    times = np.asarray(times, dtype=np.float64)
    if times.size == 0:
        return np.full(grid.shape, -1)
    right = np.clip(np.searchsorted(times, grid), 0, times.size - 1)
    left = np.clip(right - 1, 0, times.size - 1)
    pick = np.where(np.abs(times[left] - grid) <= np.abs(times[right] - grid), left, right)
    return np.where(np.abs(times[pick] - grid) <= 0.5 / frame_rate + 1e-9, pick, -1)


def _sample(values: np.ndarray, index: np.ndarray) -> np.ndarray:
    out = np.full((index.size,) + values.shape[1:], np.nan)
    ok = index >= 0
    out[ok] = values[index[ok]]
    return out


def _log_directions(stream) -> Optional[tuple]:
    """(timestamps, (T, 3) directions) of a gaze log (first three columns; ``valid`` 0 -> NaN)."""
    if stream is None or len(stream) == 0 or stream.values.shape[1] < 3:
        return None
    values = np.array(stream.values[:, :3], dtype=np.float64)
    if "valid" in stream.columns:
        values[stream.values[:, stream.columns.index("valid")] == 0] = np.nan
    return np.asarray(stream.timestamps_s, dtype=np.float64), values


def _run_messages(run_dir: Path) -> Dict[str, tuple]:
    """Per function of a runner's primitives.jsonl: (timestamps, (T, k) vectors) of the valid messages.

    Only rigsense's layout (topics /sensoryInterpretation/..., metres, world frame); a run in
    DREAM's layout (/sensoryAnalysis/..., millimetres, axes set by the run's config) is refused:
    its axes are not in the log, so reading it could give silently wrong numbers.
    """
    found: Dict[str, list] = {}
    wanted = {"getBodyPose": 30, "getHeadGaze2": 3, "getEyeGaze": 3}
    dream_layout = 0
    with (run_dir / "primitives.jsonl").open() as lines:
        for number, line in enumerate(lines, 1):
            if not line.strip():
                continue
            try:
                m = json.loads(line)
            except ValueError:
                continue   # a cut-off last line
            if not isinstance(m, dict):
                continue
            topic = str(m.get("topic", ""))
            if topic.startswith("/sensoryAnalysis/"):
                dream_layout += 1
                continue
            f = m.get("function")
            vector = m.get("vector")
            if (f in wanted and topic.startswith("/sensoryInterpretation/") and m.get("state") == 1
                    and isinstance(vector, list) and len(vector) == wanted[f]
                    and isinstance(m.get("timestamp_s"), (int, float))):
                found.setdefault(f, []).append((float(m["timestamp_s"]), vector))
    if dream_layout and "getBodyPose" not in found and "getHeadGaze2" not in found:
        raise ValueError(f"run_dir: {run_dir}/primitives.jsonl holds DREAM's layout (/sensoryAnalysis/, "
                         "millimetres, the axes of the run's config, not in the log); export the session "
                         "folder, or replay it with the default primitive_layout")
    out = {}
    for f, rows in found.items():
        rows.sort(key=lambda r: r[0])
        out[f] = (np.array([r[0] for r in rows]), np.array([r[1] for r in rows], dtype=np.float64))
    return out


def from_rigsense(directory, run_dir=None, sensor: str = "kinect0", frame_rate: Optional[float] = None,
                  frame: Optional[str] = None) -> DreamSession:
    """A rigsense session folder, or a runner's output folder, as a :class:`DreamSession`.

    - A session folder (``session.json``, docs/session-format.md): the skeleton stream of
      ``sensor`` (its primary body), moved into the world frame by the rig's ``world_from_sensor``;
      head and eye gaze from the logs ``results/getHeadGaze`` / ``results/getEyeGaze`` (what
      :func:`to_rigsense_session` writes), else the simulator's ``ground_truth/getHeadGaze`` (F12)
      / ``ground_truth/getEyeGaze`` (F5), else ``run_dir``'s messages, else NaN.
    - A runner's output folder (``primitives.jsonl``, as ``run_dir`` or as ``directory``):
      getBodyPose (F4) for the skeleton when there is no session, getHeadGaze2 (F12) and getEyeGaze
      (F5) for the gaze; only valid messages.

    Samples go onto DREAM's grid (k / frame_rate from the first sample; ``frame_rate`` defaults to
    1 / the median step): each grid instant takes the sample within half a period, else null.
    Confidence is 1 for a tracked joint, 0 otherwise (the session format has no per-joint confidence).
    The metadata is the folder's ``dream_metadata.json`` when :func:`to_rigsense_session` wrote
    one, with ``rigsense`` {source, sensor, start_timestamp_s}. ``frame``: the axes :func:`write`
    gives the file (the session's ``frame``); default the frame the imported file had (saved in
    ``dream_metadata.json``), else "dream".
    """
    if frame is not None:
        _axes(frame)
    directory = Path(directory)
    run = Path(run_dir) if run_dir is not None else None
    if run is None and (directory / "primitives.jsonl").exists() and not (directory / "session.json").exists():
        run = directory
    messages = _run_messages(run) if run is not None else {}
    metadata: dict = {}
    if (directory / "session.json").exists():
        from . import world

        session = world.open_session(str(directory))
        stream = session.find(sensor, "skeleton")
        if stream is None or len(stream) == 0:
            raise ValueError(f"directory: {directory} has no {sensor} skeleton stream (docs/session-format.md)")
        pose = session.rig.sensor(sensor).world_from_sensor
        R, t = np.asarray(pose.R), np.asarray(pose.t).reshape(3)
        joints = np.asarray(stream.joints, dtype=np.float64) @ R.T + t
        joints[~np.asarray(stream.tracked, dtype=bool)] = np.nan
        times = np.asarray(stream.timestamps_s, dtype=np.float64)
        head = (_log_directions(session.find_log("results/getHeadGaze"))
                or _log_directions(session.find_log("ground_truth/getHeadGaze")))
        eyes = (_log_directions(session.find_log("results/getEyeGaze"))
                or _log_directions(session.find_log("ground_truth/getEyeGaze")))
        conf_log = session.find_log("results/dream_confidence")
        name = session.name
        extra = directory / "dream_metadata.json"
        if extra.exists():
            metadata = json.loads(extra.read_text())
            saved = metadata.pop("rigsense", {}) if isinstance(metadata, dict) else {}
            if frame is None and isinstance(saved, dict) and saved.get("frame") in FRAMES:
                frame = saved["frame"]
    elif run is not None:
        if "getBodyPose" not in messages:
            raise ValueError(f"directory: {run}/primitives.jsonl has no valid getBodyPose message")
        times, vectors = messages["getBodyPose"]
        joints = vectors.reshape(-1, 10, 3)
        head = eyes = conf_log = None
        name = run.name
    else:
        raise ValueError(f"directory: {directory} is neither a rigsense session (session.json) nor a "
                         "runner's output (primitives.jsonl)")
    head = head or messages.get("getHeadGaze2")
    eyes = eyes or messages.get("getEyeGaze")
    # Instants of several bodies share a timestamp in the stream's index; `joints` is the primary.
    keep = np.concatenate([[True], np.diff(times) > 0])
    times, joints = times[keep], joints[keep]
    frame_rate, grid = _grid(times, frame_rate)
    index = _nearest(times, grid, frame_rate)
    sampled = _sample(joints, index)
    skeleton = {d: sampled[:, k] for k, d in enumerate(_DREAM_OF_RIGSENSE)}
    tracked = np.all(np.isfinite(sampled), axis=2).astype(np.float64)
    confidence = {d: tracked[:, k] for k, d in enumerate(_DREAM_OF_RIGSENSE)}
    if conf_log is not None and len(conf_log):
        conf = _sample(np.asarray(conf_log.values, dtype=np.float64),
                       _nearest(conf_log.timestamps_s, grid, frame_rate))
        for k, column in enumerate(conf_log.columns):
            if column in JOINTS:
                confidence[column] = conf[:, k]
    gazes = []
    for entry in (head, eyes):
        gazes.append(np.full((grid.size, 3), np.nan) if entry is None
                     else _sample(entry[1], _nearest(entry[0], grid, frame_rate)))
    metadata = dict(metadata)
    frame = frame or "dream"
    metadata.setdefault("$id", name)
    metadata["rigsense"] = {"source": directory.resolve().name, "sensor": sensor, "start_timestamp_s": float(grid[0])}
    return DreamSession(frame_rate, skeleton, gazes[0], gazes[1], confidence, metadata, path=None, frame=frame)


def _dream_rig():
    """A rig of Kinect0 alone, the world its skeleton space (docs/world.md: world_from_kinect0 = diag(-1, -1, 1)).

    Intrinsics: the Kinect v1's nominal 640x480, f 525 px (rigsense.geometry.rig_from_dream gives
    DREAM's calibrated ones; the skeleton stream does not use them).
    """
    from . import _geometry

    intrinsics = {"fx": 525.0, "fy": 525.0, "cx": 319.5, "cy": 239.5, "width": 640, "height": 480,
                  "skew": 0.0, "distortion": [0.0] * 8}
    rig = {"version": 1, "world_frame": "kinect0_skeleton", "sensors": [{
        "id": "kinect0", "kind": "kinect_v1", "intrinsics": intrinsics, "depth_intrinsics": intrinsics,
        "depth_scale": 1000.0, "colour_from_depth": {"R": np.eye(3).tolist(), "t": [0.0, 0.0, 0.0]},
        "world_from_sensor": {"R": np.diag([-1.0, -1.0, 1.0]).tolist(), "t": [0.0, 0.0, 0.0]}}]}
    return _geometry.parse_rig(json.dumps(rig), "rigsense.dream rig")


def to_rigsense_session(session: Union[DreamSession, str, Path], out_dir, rig=None, name: Optional[str] = None,
                        frame: str = "dream") -> Path:
    """Writes a DREAM session as a rigsense session folder (docs/session-format.md); returns it.

    ``kinect0/skeleton.csv``: one row per sample at k / frame_rate s, in Kinect0's sensor frame
    (the rig's ``world_from_sensor`` inverted; the default rig is Kinect0 alone, world =
    its skeleton space), ``tracked`` 0 when every joint of the sample is null; ``results/getHeadGaze``
    and ``results/getEyeGaze`` (``x, y, z, valid``: world-frame headings), ``results/dream_confidence``
    (the 10 joints' confidence); ``dream_metadata.json``: the file's metadata, so that
    :func:`from_rigsense` of the folder gives it back (and the session's ``frame``, so that the
    folder exports to the axes it came from). ``frame``: how to read ``session`` when it is a file.
    ``rigsense.world.open_session`` reads the folder.
    """
    from . import world

    if not isinstance(session, DreamSession):
        session = read(session, frame=frame)
    rig = rig if rig is not None else _dream_rig()
    pose = rig.sensor("kinect0").world_from_sensor
    R, t = np.asarray(pose.R), np.asarray(pose.t).reshape(3)
    joints_in_sensor = np.ascontiguousarray((session.joints() - t) @ R)
    times = session.times_s
    tracked = np.isfinite(joints_in_sensor).any(axis=(1, 2))
    label = name or Path(str(session.id or "dream")).stem
    out_dir = Path(out_dir)
    writer = world.SessionWriter(str(out_dir), rig, name=label, duration_s=float(session.duration_s))
    gaze_columns = ["x", "y", "z", "valid"]
    conf = np.stack([session.confidence[j] for j in JOINTS], axis=1)
    for k in range(len(session)):
        when = float(times[k])
        writer.add_skeleton("kinect0", when, joints_in_sensor[k], bool(tracked[k]))
        for log, gaze in (("results/getHeadGaze", session.head_gaze[k]), ("results/getEyeGaze", session.eye_gaze[k])):
            valid = bool(np.all(np.isfinite(gaze)))
            writer.add_log(log, when, [*gaze.tolist(), 1.0 if valid else 0.0], gaze_columns)
        writer.add_log("results/dream_confidence", when, conf[k].tolist(), list(JOINTS))
    writer.close()
    meta = {k: v for k, v in session.metadata.items() if k != "rigsense"}
    meta["rigsense"] = {"frame": session.frame}
    (out_dir / "dream_metadata.json").write_text(json.dumps(meta, indent=1))
    return out_dir


# --------------------------------------------------------------------------------------------------
# Analytics

def read_object_file(path) -> dict:
    """The settings of DREAM's ObjectFile.xml (OpenCV FileStorage XML) that the analytics use.

    Returns {"robot_head_mm": (3,), "gaze_radius_mm": float, "mutual_gaze_bounds_mm":
    (min_x, max_x, min_y, max_y)}. Raises DreamFormatError naming the file and the element.
    """
    import xml.etree.ElementTree as ElementTree

    path = Path(path)
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as e:
        raise DreamFormatError(path, None, f"not XML: {e}") from None

    def numbers(tag: str, count: int):
        node = root.find(tag)
        if node is None or node.text is None:
            raise DreamFormatError(path, tag, "missing")
        try:
            values = [float(v) for v in node.text.split()]
        except ValueError:
            raise DreamFormatError(path, tag, f"must hold {count} numbers, got {node.text.strip()[:40]!r}") from None
        if len(values) != count or not all(math.isfinite(v) for v in values):
            raise DreamFormatError(path, tag, f"must hold {count} finite numbers, got {node.text.strip()[:40]!r}")
        return values

    return {"robot_head_mm": tuple(numbers("RobotHead", 3)), "gaze_radius_mm": numbers("GazeRadius", 1)[0],
            "mutual_gaze_bounds_mm": tuple(numbers(t, 1)[0] for t in ("MutualGazeMinX", "MutualGazeMaxX",
                                                                       "MutualGazeMinY", "MutualGazeMaxY"))}


def gaze_at_robot(origins_m, headings, robot_head_mm=DEFAULT_ROBOT_HEAD_MM,
                  gaze_radius_mm: float = DEFAULT_GAZE_RADIUS_MM) -> np.ndarray:
    """Per sample: 1 when the ray from ``origins_m`` along ``headings`` passes within ``gaze_radius_mm``
    of the robot head (in front of the origin), 0 when not, -1 when a value is missing.

    The test reads ObjectFile.xml's RobotHead and GazeRadius as a sphere around the robot's head;
    its MutualGaze Min/Max X/Y bounds are not used (their plane and frame are not stated: they do
    not contain the robot head's own position in either y convention).
    """
    origins = np.asarray(origins_m, dtype=np.float64)
    d = np.asarray(headings, dtype=np.float64)
    robot = np.asarray(robot_head_mm, dtype=np.float64).reshape(3) / 1000.0
    norm = np.linalg.norm(d, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        d = d / norm[:, None]
        v = robot - origins
        along = np.einsum("ij,ij->i", v, d)
        miss = np.linalg.norm(v - along[:, None] * d, axis=1)
    out = np.where((along > 0) & (miss <= gaze_radius_mm / 1000.0), 1, 0)
    unknown = ~(np.isfinite(origins).all(axis=1) & np.isfinite(d).all(axis=1) & (norm > 1e-9))
    out[unknown] = -1
    return out


def arms_extended(joints, min_straightness: float = 0.9, min_reach_m: float = 0.25,
                  min_elevation_deg: float = -30.0, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """(T,) bool: an arm is stretched out (DREAM's identifyTrajectory slot 4, "arms extended").

    An arm is extended when shoulder-to-hand is at least ``min_straightness`` of the summed segment
    lengths (shoulder-elbow-wrist-hand almost straight), the hand is at least ``min_reach_m`` from
    the shoulder (not a folded arm of a small child read as straight) and shoulder-to-hand rises at
    least ``min_elevation_deg`` above the horizontal (an arm hanging down is straight, not
    extended). DREAM's own rule is not published; this is rigsense's. ``joints``: (T, 10, 3)
    upper-body order, metres; ``up``: the world's up (y).
    """
    j = np.asarray(joints, dtype=np.float64)
    up = np.asarray(up, dtype=np.float64) / np.linalg.norm(up)
    out = np.zeros(j.shape[0], dtype=bool)
    for shoulder, elbow, wrist, hand in ((2, 3, 4, 5), (6, 7, 8, 9)):
        with np.errstate(invalid="ignore", divide="ignore"):
            length = (np.linalg.norm(j[:, elbow] - j[:, shoulder], axis=1) + np.linalg.norm(j[:, wrist] - j[:, elbow], axis=1)
                      + np.linalg.norm(j[:, hand] - j[:, wrist], axis=1))
            arm = j[:, hand] - j[:, shoulder]
            reach = np.linalg.norm(arm, axis=1)
            rise = arm @ up
            out |= ((reach >= min_straightness * length) & (reach >= min_reach_m)
                    & (rise >= reach * math.sin(math.radians(min_elevation_deg))))
    return out


def _episodes(flags: np.ndarray, frame_rate: float, min_s: float = 0.0) -> List[tuple]:
    """(start_s, end_s) of each run of True at least ``min_s`` long."""
    f = np.concatenate([[False], np.asarray(flags, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(f.astype(np.int8)))
    runs = [(s / frame_rate, e / frame_rate) for s, e in zip(edges[::2], edges[1::2])]
    return [r for r in runs if r[1] - r[0] >= min_s]


def _stats(values: np.ndarray) -> dict:
    v = values[np.isfinite(values)]
    if v.size == 0:
        return {"median": None, "p10": None, "p90": None}
    p10, median, p90 = np.percentile(v, [10, 50, 90])
    return {"median": round(float(median), 2), "p10": round(float(p10), 2), "p90": round(float(p90), 2)}


def analyse(session: DreamSession, robot_head_mm=DEFAULT_ROBOT_HEAD_MM, gaze_radius_mm: float = DEFAULT_GAZE_RADIUS_MM,
            floor_y: Optional[float] = None, max_gap_s: float = 2.0) -> dict:
    """The body analytics of one session with rigsense's kernels (a JSON-able dict).

    - ``arm_angles_deg``: ``rigsense.body.arm_angles`` (F2) per arm, median / p10 / p90 of
      elevation and azimuth;
    - ``hands``: path length (m, of 0.2 s means) and the fraction of samples with the hand above its shoulder;
    - ``waving``: ``rigsense.body.is_waving`` (F20) episodes; ``arms_extended``: :func:`arms_extended`
      episodes of at least 0.5 s;
    - ``posture``: ``rigsense.body.posture`` seconds sitting / standing, only with ``floor_y`` (the
      floor's y in metres: DREAM's files do not give it, the upper body alone cannot tell);
    - ``zones``: the shoulder centre on the child's left (x < 0) or right of Kinect0's axis
      (``rigsense.body.ZoneMap.split_between``); ``gaze``: the head heading at the robot
      (:func:`gaze_at_robot`; ``robot_head_mm`` in the session's file frame, as ObjectFile.xml
      gives it); ``activity``: waving / arms extended / neither. Seconds per
      category with ``rigsense.body.time_per_category`` (the thesis's 2 s gap rule).
    """
    from . import body

    joints = session.joints()
    times, rate = session.times_s, session.frame_rate
    n = len(session)
    out: dict = {"id": session.id, "samples": n, "frame_rate": rate, "duration_s": round(session.duration_s, 3),
                 "tracked_fraction": round(float(np.mean(np.isfinite(joints).all(axis=(1, 2)))) if n else 0.0, 4)}
    angles = body.arm_angles(joints, "upper_body") if n else np.zeros((0, 4))
    out["arm_angles_deg"] = {name: _stats(angles[:, k]) for k, name in
                             enumerate(("left_elevation", "left_azimuth", "right_elevation", "right_azimuth"))}
    hands = {}
    for side, (shoulder, hand) in (("left", (2, 5)), ("right", (6, 9))):
        h = joints[:, hand]
        # Path on 0.2 s means (per-sample noise of 1 cm would otherwise add about 1 m a minute).
        block = max(1, int(round(0.2 * rate)))
        m = (n // block) * block
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)   # a block of NaN: mean NaN, no step
            means = np.nanmean(h[:m].reshape(-1, block, 3), axis=1) if m else np.zeros((0, 3))
        steps = np.linalg.norm(np.diff(means, axis=0), axis=1) if len(means) > 1 else np.zeros(0)
        above = h[:, 1] > joints[:, shoulder, 1]
        seen = np.isfinite(h[:, 1]) & np.isfinite(joints[:, shoulder, 1])
        hands[side] = {"path_m": round(float(np.nansum(steps)), 3),
                       "above_shoulder_fraction": round(float(above[seen].mean()) if seen.any() else 0.0, 4)}
    out["hands"] = hands
    waving = body.is_waving(joints, "upper_body", rate) if n else np.zeros(0, dtype=bool)
    extended = arms_extended(joints)
    out["waving"] = {"episodes": len(_episodes(waving, rate)), "seconds": round(float(waving.sum() / rate), 3)}
    ext = _episodes(extended, rate, 0.5)
    out["arms_extended"] = {"episodes": len(ext), "seconds": round(float(sum(e - s for s, e in ext)), 3)}
    categories = {}
    zones = body.ZoneMap.split_between("left (x < 0)", [-1.0, 0.0, 0.0], "right (x >= 0)", [1.0, 0.0, 0.0])
    torso = joints[:, 0]
    zone = np.array(zones.zone_names(np.nan_to_num(torso)) if n else [], dtype=object)
    zone[~np.isfinite(torso).all(axis=1)] = "not tracked"
    categories["zones"] = zone
    robot_in_world_mm = np.asarray(robot_head_mm, dtype=np.float64).reshape(3) * _axes(session.frame)
    looking = gaze_at_robot(joints[:, 1], session.head_gaze, robot_in_world_mm, gaze_radius_mm)
    categories["gaze"] = np.array(["no data", "elsewhere", "at the robot"], dtype=object)[looking + 1]
    activity = np.where(waving, "waving", np.where(extended, "arms extended", "neither")).astype(object)
    activity[~np.isfinite(joints[:, [2, 3, 4, 5, 6, 7, 8, 9]]).all(axis=(1, 2))] = "not tracked"
    categories["activity"] = activity
    if floor_y is not None:
        categories["posture"] = body.posture(joints, "upper_body", floor_y, rate).astype(object)
    out["gaze"] = {"at_robot_fraction_of_known": round(float(np.mean(looking[looking >= 0] == 1)) if (looking >= 0).any() else 0.0, 4),
                   "robot_head_mm": [float(v) for v in robot_head_mm], "robot_head_frame": session.frame,
                   "gaze_radius_mm": float(gaze_radius_mm)}
    out["seconds"] = {}
    for name, labels in categories.items():
        result = body.time_per_category(times, list(labels), max_gap_s) if n else {"seconds": {}}
        out["seconds"][name] = {k: round(v, 3) for k, v in result["seconds"].items()}
    out["posture"] = out["seconds"].get("posture") if floor_y is not None else None
    out["issues"] = list(session.issues)
    return out


def report(session, out_dir, plots: bool = True, **options) -> dict:
    """Writes ``report.md``, ``analytics.json`` and (with ``plots``) the thesis's figures into ``out_dir``.

    ``session``: a :class:`DreamSession` or a DREAM file; ``options`` go to :func:`analyse`. Figures
    (``rigsense.plots``): pie charts of the time per zone, gaze target, activity and posture (thesis
    Fig. 24), the head's trajectory seen from above (Fig. 25) and the right hand's height over time
    (Fig. 26). Returns the analytics.
    """
    if not isinstance(session, DreamSession):
        session = read(session)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    result = analyse(session, **options)
    (out_dir / "analytics.json").write_text(json.dumps(result, indent=1))
    meta = session.metadata
    lines = [f"# DREAM session {session.id or session.path}", "",
             f"File: `{session.path}`" if session.path else "", "",
             "| field | value |", "|---|---|"]
    participant = meta.get("participant") if isinstance(meta.get("participant"), dict) else {}
    for label, value in (("date", meta.get("date")), ("condition", meta.get("condition")), ("task", meta.get("task")),
                         ("participant", participant.get("id")), ("gender", participant.get("gender")),
                         ("age (months)", participant.get("ageInMonths", participant.get("age")))):
        lines.append(f"| {label} | {json.dumps(value) if isinstance(value, dict) else value} |")
    lines += [f"| samples | {result['samples']} at {result['frame_rate']:g} Hz ({result['duration_s']:.1f} s) |",
              f"| skeleton tracked | {100 * result['tracked_fraction']:.1f} % of samples |", "",
              "## Arms (getArmAngle, degrees: median [p10, p90])", "",
              "| angle | median | p10 | p90 |", "|---|---|---|---|"]
    for name, s in result["arm_angles_deg"].items():
        lines.append(f"| {name} | {s['median']} | {s['p10']} | {s['p90']} |")
    lines += ["", "| hand | path (m) | above its shoulder |", "|---|---|---|"]
    for side, h in result["hands"].items():
        lines.append(f"| {side} | {h['path_m']} | {100 * h['above_shoulder_fraction']:.1f} % |")
    lines += ["", f"Waving (identifyTrajectory): {result['waving']['episodes']} episodes, {result['waving']['seconds']} s. "
              f"Arms extended (>= 0.5 s): {result['arms_extended']['episodes']} episodes, {result['arms_extended']['seconds']} s. "
              f"Head gaze at the robot: {100 * result['gaze']['at_robot_fraction_of_known']:.1f} % of the samples with gaze "
              f"(within {result['gaze']['gaze_radius_mm']:g} mm of the robot head at {result['gaze']['robot_head_mm']} mm).", ""]
    if result["posture"] is None:
        lines += ["Posture: not classified (the files give no floor; pass floor_y / --floor-y).", ""]
    lines += ["## Time per category (seconds)", ""]
    for name, seconds in result["seconds"].items():
        lines.append(f"- {name}: " + ", ".join(f"{k} {v:.1f} s" for k, v in sorted(seconds.items())))
    if session.issues:
        lines += ["", "## Reader's notes", ""] + [f"- {issue}" for issue in session.issues]
    if plots and len(session):
        import matplotlib.pyplot as plt

        from . import plots as figures

        lines += ["", "## Figures", ""]

        def keep(fig, file, caption):
            plt.close(fig)
            lines.extend([f"![{caption}]({file})", ""])

        for name, seconds in result["seconds"].items():
            if sum(seconds.values()) > 0:
                keep(figures.time_pie(seconds, title=f"Time per {name}", path=out_dir / f"pie_{name}.png"),
                     f"pie_{name}.png", f"time per {name}")
        head = session.skeleton["head"]
        if np.isfinite(head).all(axis=1).sum() >= 2:
            keep(figures.trajectory_scatter(head, horizontal=("x", "z"), colour_by=session.times_s,
                                            sensors={"Kinect0": (0.0, 0.0, 0.0)}, title="The child's head (from above)",
                                            path=out_dir / "trajectory.png"), "trajectory.png", "head trajectory")
            keep(figures.joint_time_series(session.times_s, session.skeleton["hand_right"], "y", "right hand",
                                           path=out_dir / "hand_right_y.png"), "hand_right_y.png", "right hand height")
    (out_dir / "report.md").write_text("\n".join(lines) + "\n")
    return result


# --------------------------------------------------------------------------------------------------
# Command line

def _report_one(job):
    path, out, plots, options, frame = job
    started = time.perf_counter()
    try:
        result = report(read(path, frame=frame), out, plots=plots, **options)
        return path, result, None, time.perf_counter() - started
    except (ValueError, OSError) as e:
        return path, None, str(e), time.perf_counter() - started


def _triple(text: str) -> tuple:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be three numbers x,y,z, got {text!r}") from None
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"must be three finite numbers x,y,z, got {text!r}")
    return values


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m rigsense.dream",
                                     description="DREAM dataset session files: export, import, report (docs/dream.md).")
    sub = parser.add_subparsers(dest="command", required=True)
    export = sub.add_parser("export", help="a rigsense session (or runner output) -> a dream.1.1 JSON file",
                            description="Writes SESSION_DIR (a rigsense session folder or a runner's --output "
                                        "folder) as a DREAM file that validates against dream.1.1.json.")
    export.add_argument("session_dir")
    export.add_argument("out", help="the DREAM JSON file to write")
    export.add_argument("--metadata", help="a JSON file of metadata (participant, condition, task, date, ados)")
    export.add_argument("--run", help="the runner's output folder of this session (gaze from primitives.jsonl)")
    export.add_argument("--sensor", default="kinect0", help="the skeleton stream's sensor (default kinect0)")
    export.add_argument("--frame-rate", type=float, help="DREAM's sample rate (default: the stream's)")
    frame_help = ("the file's axes: dream (default: Kinect0's colour camera, x right, y down) or world "
                  "(rigsense's: x to the child's right, y up); docs/dream.md")
    export.add_argument("--frame", choices=FRAMES, help=frame_help.replace("dream (default: ", "dream (default, unless the "
                        "folder was imported from a file in world axes: "))
    imp = sub.add_parser("import", help="a DREAM JSON file -> a rigsense session folder",
                         description="Writes DREAM.json as a rigsense session folder (Kinect0's skeleton stream, "
                                     "gaze logs) that rigsense.world.open_session reads.")
    imp.add_argument("dream")
    imp.add_argument("out_dir", help="the session folder to create")
    imp.add_argument("--frame", choices=FRAMES, default="dream", help=frame_help)
    rep = sub.add_parser("report", help="per DREAM file: body analytics and figures (report.md + PNGs)",
                         description="Per DREAM file, OUT/<file name>/report.md, analytics.json and figures, and "
                                     "OUT/summary.csv; a file that cannot be read is named and skipped (exit 1).")
    rep.add_argument("files", nargs="+", metavar="DREAM.json")
    rep.add_argument("--out", default="dream-reports", help="output folder (default dream-reports)")
    rep.add_argument("--no-plots", action="store_true", help="tables only (much faster)")
    rep.add_argument("--jobs", type=int, default=1, help="sessions in parallel (processes, default 1)")
    rep.add_argument("--object-file", help="DREAM's ObjectFile.xml: the robot head and gaze radius from it")
    rep.add_argument("--robot-head", type=_triple,
                     help="robot head x,y,z in mm in the file's frame (default 0,-140,130, ObjectFile.xml's)")
    rep.add_argument("--gaze-radius", type=float, help="mm around the robot head that count as at it (default 200)")
    rep.add_argument("--floor-y", type=float, help="the floor's y in metres (posture is classified only with it)")
    rep.add_argument("--frame", choices=FRAMES, default="dream", help=frame_help)
    rep.add_argument("--quiet", action="store_true", help="no progress line")
    return parser


def _report_command(args) -> int:
    options = {}
    if args.object_file:
        settings = read_object_file(args.object_file)
        options.update(robot_head_mm=settings["robot_head_mm"], gaze_radius_mm=settings["gaze_radius_mm"])
    if args.robot_head is not None:
        options["robot_head_mm"] = args.robot_head
    if args.gaze_radius is not None:
        options["gaze_radius_mm"] = args.gaze_radius
    if args.floor_y is not None:
        options["floor_y"] = args.floor_y
    if args.jobs < 1:
        raise ValueError(f"--jobs: must be >= 1, got {args.jobs}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    names, jobs = set(), []
    for f in args.files:
        stem = Path(f).stem
        name, k = stem, 1
        while name in names:
            k += 1
            name = f"{stem}-{k}"
        names.add(name)
        jobs.append((f, str(out / name), not args.no_plots, options, args.frame))
    tty = sys.stderr.isatty() and not args.quiet
    started = time.perf_counter()
    rows, failed = [], []

    def results():
        if args.jobs == 1:
            yield from map(_report_one, jobs)
        else:
            import multiprocessing

            with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
                yield from pool.imap(_report_one, jobs)

    for done, (path, result, error, _) in enumerate(results(), 1):
        if error is not None:
            failed.append(error)
            if not args.quiet:
                print(("\n" if tty else "") + f"skipped: {error}", file=sys.stderr)
        else:
            rows.append((path, result))
        if tty:
            elapsed = time.perf_counter() - started
            print(f"\r[{done}/{len(jobs)}] {60 * done / max(elapsed, 1e-9):.1f} sessions/min  {Path(path).name[:40]:40s}",
                  end="", file=sys.stderr, flush=True)
    if tty:
        print(file=sys.stderr)
    with (out / "summary.csv").open("w") as f:
        f.write("file,id,samples,duration_s,tracked_fraction,waving_episodes,waving_s,arms_extended_episodes,"
                "arms_extended_s,gaze_at_robot_fraction\n")
        for path, r in rows:
            f.write(f"{json.dumps(path)},{json.dumps(str(r['id']))},{r['samples']},{r['duration_s']},{r['tracked_fraction']},"
                    f"{r['waving']['episodes']},{r['waving']['seconds']},{r['arms_extended']['episodes']},"
                    f"{r['arms_extended']['seconds']},{r['gaze']['at_robot_fraction_of_known']}\n")
    elapsed = time.perf_counter() - started
    if not args.quiet:
        print(f"{len(rows)} sessions reported, {len(failed)} skipped, in {elapsed:.2f} s "
              f"({60 * len(jobs) / max(elapsed, 1e-9):.1f} sessions/min) -> {out}", file=sys.stderr)
    return 1 if failed else 0


def main(argv: Optional[Iterable[str]] = None) -> int:
    args = _parser().parse_args(None if argv is None else list(argv))
    try:
        if args.command == "export":
            metadata = None
            if args.metadata:
                try:
                    metadata = json.loads(Path(args.metadata).read_text())
                except ValueError as e:
                    raise ValueError(f"--metadata: {args.metadata}: not JSON: {e}") from None
                if not isinstance(metadata, dict):
                    raise ValueError(f"--metadata: {args.metadata} must hold a JSON object")
            session = from_rigsense(args.session_dir, args.run, args.sensor, args.frame_rate, args.frame)
            path = write(session, args.out, metadata)
            print(f"{path}: {len(session)} samples at {session.frame_rate:g} Hz")
            return 0
        if args.command == "import":
            session = read(args.dream, frame=args.frame)
            out = to_rigsense_session(session, args.out_dir)
            print(f"{out}: {len(session)} skeleton samples, head and eye gaze logs")
            return 0
        return _report_command(args)
    except (ValueError, OSError) as e:
        print(f"python -m rigsense.dream {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
