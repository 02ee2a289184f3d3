"""Scores the primitives on a recorded session against its ground truth (docs/world.md).

``python -m rigsense.score DIR [--json]`` replays the session through the kernels that exist in
this build (rigsense.audio's DOA, rigsense.tracking's table tracker, rigsense.face's eye centres)
into a :class:`rigsense.world.WorldState`, evaluates the primitives (rigsense.world.primitives) and
compares them with ``ground_truth/*.csv``: angles in degrees, positions in millimetres, ids and
states as accuracies. A metric whose kernel is not in this build is ``null`` (the ``kernels``
entry says which were used).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from typing import Dict, List, Optional

import numpy as np

from . import world as _world
from .world import SoundDirection, WorldState, open_session, primitives

__all__ = [
    "REQUIRED", "format_table", "score", "simulator_face_detector_options",
]


REQUIRED = ("selected_camera_accuracy", "sound_side_accuracy", "object_id_switches", "gaze_error_deg_median",
            "mutual_gaze_accuracy", "arm_angle_error_deg_median")


def _recorded(session, sensor: str, kind: str):
    """The session's stream of `sensor` and `kind` when it holds anything, else None."""
    stream = session.find(sensor, kind)
    return stream if stream is not None and len(stream) > 0 else None


class _Truth:
    """One ground-truth log: timestamps (N,), and a column by name."""

    def __init__(self, stream):
        self.t = np.asarray(stream.timestamps_s)
        self.values = np.asarray(stream.values)
        self.columns = list(stream.columns)

    def __call__(self, *names) -> np.ndarray:
        return self.values[:, [self.columns.index(n) for n in names]]

    def at(self, timestamps) -> np.ndarray:
        """Row index of the ground truth nearest to each timestamp."""
        i = np.clip(np.searchsorted(self.t, timestamps), 1, len(self.t) - 1)
        return np.where(np.abs(self.t[i - 1] - timestamps) <= np.abs(self.t[i] - timestamps), i - 1, i)


def _median(x) -> Optional[float]:
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(np.median(x)) if x.size else None


def _world_from(rig, sensor: str) -> np.ndarray:
    return np.asarray(rig.sensor(sensor).world_from_sensor.matrix)


def score(directory: str, max_frames: Optional[int] = None, landmark_model: str = "default") -> Dict[str, object]:
    """Runs the primitives over the session in `directory`; returns the metrics (JSON-ready).

    Parameters
    ----------
    directory : a session folder (docs/session-format.md) with ground_truth/ logs
    max_frames : score only the first frames (for quick tests); None for all
    landmark_model : the camera selection's and gaze's landmarks, as the runner's ``landmark_model``
        setting: "default" (or ""), "turned" or a model file (LandmarkDetector.named). A model other
        than the default that does not load is an OSError naming it, not a skipped kernel.
    """
    session = open_session(directory)
    # A log or stream the reader skipped (a bad header, a cut-off file) is empty and named in
    # session.issues: it is left out, and what it would have scored stays None.
    truth = {s.name[len("ground_truth/"):]: _Truth(s) for s in session.streams
             if s.kind == "log" and s.name.startswith("ground_truth/") and len(s) > 0}
    if not truth:
        raise ValueError(f"directory: {directory} has no ground_truth/ logs to score against")
    out: Dict[str, object] = {name: None for name in REQUIRED}
    kernels: Dict[str, Optional[str]] = {}
    out["session"] = session.name
    out["issues"] = [str(i) for i in session.issues]
    _score_skeleton(session, truth, out, kernels, max_frames)
    _score_sound(session, truth, out, kernels)
    _score_objects(session, truth, out, kernels, max_frames)
    _score_eyes(session, truth, out, kernels, max_frames)
    _score_camera_selection_and_gaze(session, truth, out, kernels, max_frames, landmark_model=landmark_model)
    out["kernels"] = kernels
    return out


def _score_skeleton(session, truth, out, kernels, max_frames):
    stream = _recorded(session, "kinect0", "skeleton")
    if stream is None or "getArmAngle" not in truth:
        return
    T = _world_from(session.rig, "kinect0")
    joints = np.asarray(stream.joints) @ T[:3, :3].T + T[:3, 3]
    times = np.asarray(stream.timestamps_s)
    if any(len(instant) > 1 for instant in stream.bodies):
        joints, times = _child_bodies(stream, T, times, truth["getBodyPose"])
        kernels["skeleton_bodies"] = "the body nearest the true child's shoulder centre (several per instant)"
    if max_frames:
        joints, times = joints[:max_frames], times[:max_frames]
    world = WorldState()
    arm_errors, joint_errors, hand_errors, waving_hits = [], [], [], []
    gt_arm, gt_pose, gt_wave = truth["getArmAngle"], truth["getBodyPose"], truth["identifyTrajectory"]
    rows = gt_arm.at(times)
    for k, (t, j) in enumerate(zip(times, joints)):
        world.set_skeleton(float(t), j)
        arm = primitives.getArmAngle(world).encode()
        expected = gt_arm.values[rows[k], :4]
        if arm.size == 4:
            e = np.abs((arm - expected + 180) % 360 - 180)
            # Azimuth is undefined for an arm hanging straight down: scored above 30 deg elevation.
            e[1] = e[1] if expected[0] > 30 else np.nan
            e[3] = e[3] if expected[2] > 30 else np.nan
            arm_errors.extend(e)
        pose = primitives.getBodyPose(world).encode().reshape(10, 3)
        truth_pose = gt_pose.values[gt_pose.at([t])[0], :30].reshape(10, 3)
        joint_errors.extend(1000 * np.linalg.norm(pose - truth_pose, axis=1))
        hands = primitives.getHands(world).encode().reshape(2, 3)
        hand_errors.extend(1000 * np.linalg.norm(hands - truth_pose[[5, 9]], axis=1))
        waving_hits.append(primitives.identifyTrajectory(world).waving == bool(gt_wave.values[gt_wave.at([t])[0], 0]))
    kernels["skeleton"] = "session skeleton stream (Kinect tracker) -> rigsense.world.primitives"
    out["arm_angle_error_deg_median"] = _median(arm_errors)
    out["body_joint_error_mm_median"] = _median(joint_errors)
    out["hand_error_mm_median"] = _median(hand_errors)
    out["waving_accuracy"] = float(np.mean(waving_hits)) if waving_hits else None
    out["skeleton_frames"] = int(len(times))


def _child_bodies(stream, world_from_kinect, times, gt_pose, within_m: float = 0.3):
    """A stream with several bodies per instant (a two-person session, docs/world.md): per instant
    the body nearest the true child's shoulder centre (within `within_m`), instants without one left
    out. This scores the primitives' kernels on the child's skeleton; which body the runner takes
    for the child is rigsense.score_people's question."""
    kept_joints, kept_times = [], []
    for t, instant in zip(times, stream.bodies):
        child = gt_pose.values[gt_pose.at([t])[0], :3]
        best, best_d = None, within_m
        for body in instant.values():
            in_world = np.asarray(body) @ world_from_kinect[:3, :3].T + world_from_kinect[:3, 3]
            d = float(np.linalg.norm(in_world[0] - child))
            if d < best_d:
                best, best_d = in_world, d
        if best is not None:
            kept_joints.append(best)
            kept_times.append(t)
    return np.asarray(kept_joints).reshape(-1, 10, 3), np.asarray(kept_times)


def _events(gt) -> List[tuple]:
    """Contiguous runs where the ground truth of getSoundDirection is valid: (start, end, azimuth_deg)."""
    valid = gt("valid")[:, 0] > 0
    az = gt("horizontal_deg")[:, 0]
    events, start = [], None
    for i, v in enumerate(valid):
        if v and start is None:
            start = i
        if (not v or i == len(valid) - 1) and start is not None:
            end = i if v else i - 1
            events.append((gt.t[start], gt.t[end], float(az[start])))
            start = None
    return events


def _score_sound(session, truth, out, kernels):
    stream = _recorded(session, "kinect0", "audio")
    if stream is None or "getSoundDirection" not in truth:
        return
    try:
        from . import audio as rs_audio
    except ImportError:
        kernels["sound_direction"] = None
        return
    from .sim.rig import KINECT_MICS
    samples, fs, start_s = _world.read_audio(stream)
    world = WorldState()
    correct, errors = [], []
    for begin, end, azimuth in _events(truth["getSoundDirection"]):
        a = int((begin - start_s) * fs)
        b = int((end - start_s) * fs)
        block = np.ascontiguousarray(samples[max(a, 0):b])
        estimate_deg, confidence = rs_audio.estimate_doa(block, fs, KINECT_MICS)
        if not math.isfinite(estimate_deg):
            correct.append(False)
            continue
        level_db = 20 * np.log10(max(float(np.sqrt(np.mean(block ** 2))), 1e-12))
        world.set_sound(float(end), SoundDirection(math.radians(estimate_deg), 0.0, level_db, confidence))
        heard = primitives.getSoundDirection(world)
        correct.append(bool(heard) and heard.side == primitives.sound_side(math.radians(azimuth)))
        errors.append(abs(estimate_deg - azimuth))
    kernels["sound_direction"] = "rigsense.audio.estimate_doa"
    out["sound_events"] = len(correct)
    out["sound_side_accuracy"] = float(np.mean(correct)) if correct else None
    out["sound_azimuth_error_deg_median"] = _median(errors)


def _score_objects(session, truth, out, kernels, max_frames):
    colour, depth = _recorded(session, "kinect1", "colour"), _recorded(session, "kinect1", "depth")
    if colour is None or depth is None or "trackObject" not in truth:
        return
    try:
        from . import tracking as rs_tracking
    except ImportError:
        kernels["object_tracking"] = None
        return
    import cv2

    T = _world_from(session.rig, "kinect1")
    sensor = session.rig.sensor("kinect1")
    K = np.asarray(sensor.colour.K)
    depth_scale = sensor.depth_scale
    tracker = rs_tracking.TableObjectTracker()
    gt_track, gt_objects = truth["trackObject"], truth["getObjects"]
    depth_by_time = dict(zip(np.round(depth.timestamps_s, 6), depth.files))
    world = WorldState()
    assigned: Dict[int, List[int]] = {0: [], 1: []}
    position_errors, slot_errors, matched = [], [], []
    files = list(zip(colour.timestamps_s, colour.files))[: max_frames or None]
    for t, file in files:
        depth_file = depth_by_time.get(round(float(t), 6))
        if depth_file is None:
            continue
        bgr = _world.read_colour(file)
        depth_m = (_world.read_depth(depth_file).astype(np.float32) / depth_scale)
        depth_m[depth_m <= 0] = np.nan
        frame = tracker.process(bgr, depth_m, K)
        ids = list(frame.ids)
        positions = np.asarray(frame.positions).reshape(-1, 3)
        ok = np.all(np.isfinite(positions), axis=1)
        ids = [i for i, keep in zip(ids, ok) if keep]
        positions_world = positions[ok] @ T[:3, :3].T + T[:3, 3]
        world.set_objects(float(t), [int(i) for i in ids], positions_world.reshape(-1, 3))
        row = gt_track.at([t])[0]
        for toy in (0, 1):
            expected = gt_track.values[row, 3 * toy:3 * toy + 3]
            if not ids:
                matched.append(False)
                continue
            d = np.linalg.norm(positions_world - expected, axis=1)
            best = int(np.argmin(d))
            hit = d[best] < 0.06
            matched.append(bool(hit))
            if hit:
                assigned[toy].append(int(ids[best]))
                tracked = primitives.trackObject(world, int(ids[best])).encode()
                position_errors.append(1000 * np.linalg.norm(tracked - expected))
        slots = primitives.getObjects(world).encode()
        expected_slots = gt_objects.values[gt_objects.at([t])[0]]
        for s in (0, 4):
            if slots[s + 3] > 0:
                slot_errors.append(1000 * np.linalg.norm(slots[s:s + 3] - expected_slots[s:s + 3]))
    switches = sum(int(np.sum(np.diff(np.asarray(a)) != 0)) for a in assigned.values() if len(a) > 1)
    kernels["object_tracking"] = "rigsense.tracking.TableObjectTracker"
    out["object_id_switches"] = int(switches)
    out["object_match_fraction"] = float(np.mean(matched)) if matched else None
    out["object_position_error_mm_median"] = _median(position_errors)
    out["object_slot_error_mm_median"] = _median(slot_errors)
    del cv2


def _score_eyes(session, truth, out, kernels, max_frames, every: int = 5):
    """Eye centres in the most frontal camera's image: OpenCV's face cascade + rigsense.face's
    eye_centres_in_face, against the ground-truth pupils projected into that camera (pixels)."""
    if "selectedCamera" not in truth or "getEyes" not in truth:
        return
    try:
        from . import face as rs_face
        eye_centres = rs_face.eye_centres_in_face
    except (ImportError, AttributeError):
        kernels["eye_centres"] = None
        return
    import cv2

    cascade = cv2.CascadeClassifier("/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml")
    if cascade.empty():
        kernels["eye_centres"] = None
        return
    gt_cam, gt_eyes = truth["selectedCamera"], truth["getEyes"]
    errors, found, tried = [], 0, 0
    n = len(gt_cam.t) if not max_frames else min(max_frames, len(gt_cam.t))
    for row in range(0, n, every):
        camera = f"camera{int(gt_cam.values[row, 0])}"
        stream = _recorded(session, camera, "colour")
        if stream is None:
            continue
        t = gt_cam.t[row]
        frame = int(np.argmin(np.abs(np.asarray(stream.timestamps_s) - t)))
        grey = cv2.cvtColor(_world.read_colour(stream.files[frame]), cv2.COLOR_BGR2GRAY)
        tried += 1
        faces = cascade.detectMultiScale(grey, 1.1, 4, minSize=(40, 40))
        if len(faces) == 0:
            continue
        found += 1
        box = tuple(int(v) for v in max(faces, key=lambda f: f[2] * f[3]))
        (ax, ay, _, _), (bx, by, _, _) = eye_centres(grey, box)
        T = _world_from(session.rig, camera)
        K = np.asarray(session.rig.sensor(camera).colour.K)
        pupils = gt_eyes.values[gt_eyes.at([t])[0], :6].reshape(2, 3)
        x = (pupils - T[:3, 3]) @ T[:3, :3]
        uv = (x @ K.T)[:, :2] / x[:, 2:3]
        found_uv = np.array([[ax, ay], [bx, by]])
        straight = np.linalg.norm(found_uv - uv, axis=1)
        swapped = np.linalg.norm(found_uv - uv[::-1], axis=1)
        errors.extend(straight if straight.sum() <= swapped.sum() else swapped)
    kernels["eye_centres"] = "cv2 frontal-face cascade + rigsense.face.eye_centres_in_face"
    out["face_detection_rate_selected_camera"] = found / tried if tried else None
    out["eye_centre_error_px_median"] = _median(errors)


# The face model's head frame (face_model_3d.hpp: y down, z into the head) turned into the gaze
# kernels' head frame (gaze_angles.hpp: y to the chin, z out of the face): 180 deg about y.
_GAZE_HEAD_FROM_MODEL_HEAD = np.diag([-1.0, 1.0, -1.0])


def _angle_deg(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b)), a.dot(b))))


def _score_camera_selection_and_gaze(session, truth, out, kernels, max_frames, gaze_every: int = 3,
                                     clear_margin_deg: float = 5.0, landmark_model: str = "default"):
    """Report 001 §5.1 and §3.1 end to end on the cameras' images: every camera's face
    (rigsense.face.FaceDetector) and landmarks (LandmarkDetector.named(landmark_model)), the selection among
    them (CameraSelector: landmark shape, detection score, head yaw, with hysteresis), and on the
    selected camera the head pose (head_pose), the pupils (eye_centre, improved IDO, in the eye
    regions the landmarks' corners give), the gaze (eq 3-4 composed with the head pose) and mutual
    gaze with the robot head (MutualGazeTracker). The selector sees every frame (its hysteresis
    counts frame sets, as in the runner); it is scored against ground_truth/selectedCamera at every
    frame, and on the frames where the most frontal camera leads the next by `clear_margin_deg` or
    more (closer than that the head-pose kernel's own spread, about 5 deg per view on these
    renders, decides). Gaze and mutual gaze are scored at every `gaze_every`-th frame."""
    needed = ("selectedCamera", "getEyeGaze", "checkMutualGaze")
    if any(name not in truth for name in needed):
        return
    try:
        from . import face as rs_face
        detector = rs_face.LandmarkDetector.named(landmark_model)
    except (ImportError, AttributeError, OSError, RuntimeError, ValueError) as e:
        if landmark_model not in ("", "default"):
            raise  # the caller asked for this model: its failure is the answer, not a skipped kernel
        kernels["camera_selection"] = None
        kernels["gaze"] = None
        out["camera_selection_unavailable"] = str(e)
        return
    from .sim.scenario import ROBOT_HEAD

    cameras = [sensor.id for sensor in session.rig.sensors if sensor.kind == "camera"]
    streams = {c: _recorded(session, c, "colour") for c in cameras}
    cameras = [c for c in cameras if streams[c] is not None]
    if not cameras:
        return
    index_of = {c: int(c[len("camera"):]) if c[len("camera"):].isdigit() else k for k, c in enumerate(cameras)}
    K_of = {c: np.asarray(session.rig.sensor(c).colour.K) for c in cameras}
    world_from = {c: _world_from(session.rig, c) for c in cameras}
    selector = rs_face.CameraSelector({index_of[c]: K_of[c] for c in cameras})
    detector_options = simulator_face_detector_options()
    # One detector per camera: a FaceDetector is not thread-safe, and building one per call (what
    # detect_faces with options does) reloads the cascade, ~50 ms, each time.
    face_detectors = {c: rs_face.FaceDetector(detector_options) for c in cameras}
    mutual = rs_face.MutualGazeTracker()
    gt_cam, gt_gaze, gt_mutual = truth["selectedCamera"], truth["getEyeGaze"], truth["checkMutualGaze"]
    times = {c: np.asarray(streams[c].timestamps_s) for c in cameras}

    def camera_view(c, t):
        """(camera, grey image, landmarks or None, detection confidence) at time t."""
        frame = int(np.argmin(np.abs(times[c] - t)))
        grey = _world.read_colour(streams[c].files[frame])
        grey = grey if grey.ndim == 2 else grey.mean(axis=2).astype(np.uint8)
        found = face_detectors[c].detect(grey)
        if not found:
            return c, grey, None, None
        x, y, w, h, score = max(found, key=lambda f: f[2] * f[3])
        return c, grey, detector.fit(grey, (x, y, w, h)), rs_face.detection_confidence(score, detector_options)

    # The cameras' detections are independent (and release the GIL): one thread per core.
    workers = ThreadPoolExecutor(max_workers=max(1, min(len(cameras), os.cpu_count() or 1)))
    selection_hits, clear_hits, gaze_errors, mutual_hits, switches = [], [], [], [], 0
    last_selected = None
    n = len(gt_cam.t) if not max_frames else min(max_frames, len(gt_cam.t))
    for row in range(n):
        t = gt_cam.t[row]
        views, faces = {}, {}
        for c, grey, landmarks, confidence in workers.map(lambda c: camera_view(c, t), cameras):
            if landmarks is None:
                views[index_of[c]] = None
                continue
            views[index_of[c]] = (landmarks, confidence)
            faces[c] = (grey, landmarks)
        selection = selector.update(views)
        true_camera = int(gt_cam.values[row, 0])
        hit = bool(selection.state == 1 and selection.id == true_camera)
        selection_hits.append(hit)
        true_angles = np.sort(gt_cam.values[row, 2:2 + len(cameras)])
        if len(true_angles) < 2 or true_angles[1] - true_angles[0] >= clear_margin_deg:
            clear_hits.append(hit)
        if selection.state == 1:
            switches += int(last_selected is not None and selection.id != last_selected)
            last_selected = selection.id
        if row % gaze_every:
            continue
        chosen = next((c for c in cameras if index_of[c] == selection.id), None)
        origin, direction = None, None
        if selection.state == 1 and chosen in faces:
            origin, direction = _gaze_in_world(rs_face, *faces[chosen], K_of[chosen], world_from[chosen])
        truth_gaze = gt_gaze.values[gt_gaze.at([t])[0], :3]
        if direction is not None:
            gaze_errors.append(_angle_deg(direction, truth_gaze))
        state = mutual.update(origin, direction, ROBOT_HEAD)
        mutual_hits.append(bool(state) == bool(gt_mutual.values[gt_mutual.at([t])[0], 0] > 0.5))
    workers.shutdown()
    kernels["camera_selection"] = ("rigsense.face.FaceDetector + LandmarkDetector.named(%r) + CameraSelector"
                                   % (landmark_model or "default"))
    kernels["gaze"] = "head_pose + eye_centre (improved IDO) + gaze_angles + MutualGazeTracker"
    out["selected_camera_accuracy"] = float(np.mean(selection_hits)) if selection_hits else None
    out["selected_camera_accuracy_clear"] = float(np.mean(clear_hits)) if clear_hits else None
    out["selected_camera_clear_frames"] = len(clear_hits)
    out["selected_camera_frames"] = len(selection_hits)
    out["selected_camera_switches"] = int(switches)
    out["selected_camera_true_changes"] = int(np.sum(np.diff(gt_cam.values[:n, 0]) != 0))
    out["gaze_error_deg_median"] = _median(gaze_errors)
    out["gaze_frames"] = len(gaze_errors)
    out["mutual_gaze_accuracy"] = float(np.mean(mutual_hits)) if mutual_hits else None


def simulator_face_detector_options():
    """The FaceDetectorOptions for the simulator's camera frames (the scorer's, and the gaze and
    head-pose evaluations'). No histogram equalisation: on these frames (a small face on a bright
    textured background) it stretches the background and the cascade loses most faces. A finer
    pyramid (1.05) finds the ~70 px faces in 99 of 100 frames of the most frontal camera (1.1: 93),
    measured on `python -m rigsense.sim --seconds 20 --seed 3 --fps 5`."""
    from rigsense import face as rs_face

    options = rs_face.FaceDetectorOptions()
    options.equalize_histogram = False
    options.scale_factor = 1.05
    return options


def _gaze_in_world(rs_face, grey, landmarks, K, world_from_cam):
    """(origin, direction) of the gaze in the world from one camera's landmarks, or (None, None)."""
    pose = rs_face.head_pose(landmarks, K)
    if not pose.success:
        return None, None
    world_from_head = world_from_cam[:3, :3] @ np.asarray(pose.R) @ _GAZE_HEAD_FROM_MODEL_HEAD
    angles, pupils = [], []
    # FG-NET order: eye A 27 outer, 29 inner; eye B 32 outer, 34 inner (landmarks.hpp).
    for outer, inner in ((27, 29), (32, 34)):
        region = rs_face.eye_region_from_corners(tuple(landmarks[outer]), tuple(landmarks[inner]))
        x, y, _radius, _confidence = rs_face.eye_centre(grey, region, "ido")
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        pupil = (float(x), float(y))
        angles.append(rs_face.gaze_angles(pupil, tuple(landmarks[outer]), tuple(landmarks[inner])))
        pupils.append(pupil)
    if not angles:
        return None, None
    theta, phi = np.mean(np.asarray(angles), axis=0)
    direction = np.asarray(rs_face.gaze_direction((float(theta), float(phi)), world_from_head))
    cam_from_head_t = np.asarray(pose.t_m)
    pupil = np.mean(np.asarray(pupils), axis=0)
    ray = rs_face.gaze_ray(K, (float(pupil[0]), float(pupil[1])), float(cam_from_head_t[2]), world_from_cam,
                           world_from_head, (float(theta), float(phi)))
    if ray is None:
        return None, direction
    return np.asarray(ray[0]), direction


def format_table(metrics: Dict[str, object]) -> str:
    lines = [f"{'metric':44s} value"]
    for key, value in metrics.items():
        if key in ("issues", "kernels"):
            continue
        text = "null" if value is None else (f"{value:.3f}" if isinstance(value, float) else str(value))
        lines.append(f"{key:44s} {text}")
    lines.append("kernels: " + ", ".join(f"{k}={v or 'absent'}" for k, v in metrics.get("kernels", {}).items()))
    if metrics.get("issues"):
        lines.append(f"session issues ({len(metrics['issues'])}): " + "; ".join(metrics["issues"][:5]))
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rigsense.score", description="Score the primitives of a "
                                     "session against its ground truth (docs/world.md).")
    parser.add_argument("directory")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--max-frames", type=int, default=None)
    parser.add_argument("--landmark-model", default="default",
                        help="the landmarks for camera selection and gaze: default, turned or a model file "
                             "(as the runner's landmark_model)")
    args = parser.parse_args(argv)
    try:
        metrics = score(args.directory, args.max_frames, args.landmark_model)
    except (ValueError, OSError, ImportError) as e:  # ImportError: a --landmark-model without the face module
        print(f"rigsense.score: {e}", file=sys.stderr)
        return 2
    print(json.dumps(metrics, indent=None if args.json else 2) if args.json else format_table(metrics))
    return 0


if __name__ == "__main__":
    sys.exit(main())
