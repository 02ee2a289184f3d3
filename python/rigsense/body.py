"""rigsense.body: skeletons, multi-sensor fusion, arm angles, waving, posture, zones, time per category.

Arrays are numpy: joints ``(T, J, 3)`` float64 metres (NaN = not tracked) in the order of a joint set
(``'kinect_v1'`` 20 joints, ``'kinect_v2'`` 25, ``'upper_body'`` 10, see :func:`joint_names`),
states ``(T, J)`` uint8 (0 not tracked, 1 inferred, 2 tracked), timestamps ``(T,)`` seconds.
Bad input raises ``ValueError`` naming the argument. Equations and measured numbers: docs/body.md.
"""
from __future__ import annotations

import numpy as np

from . import _geometry  # noqa: F401  (RigidTransform, FileError)
from ._body import (  # noqa: F401
    ChildSelector,
    DetectedPerson,
    FusionOptions,
    JointSet,
    PoseEstimator,
    PoseEstimatorOptions,
    PersonTracker,
    PostureClassifier,
    PostureOptions,
    TimeAccounting,
    TrackedPerson,
    TrackingState,
    TrajectoryLogWriter,
    WaveDetector,
    WaveOptions,
    ZoneMap,
    arm_angles,
    body_centre,
    convert_joints,
    default_pose_model_dir,
    fit_floor,
    joint_names,
    lift_keypoints,
    load_utkinect,
    pose_depth_offsets_m,
    pose_keypoint_names,
    read_trajectory_log,
    relative_positions,
    roi_from_box,
    skeleton_from_pose,
)
from . import _body

__all__ = [
    "ChildSelector", "PersonTracker", "TrackedPerson",
    "FusionOptions", "JointSet", "PostureClassifier", "PostureOptions", "TimeAccounting", "TrackingState",
    "TrajectoryLogWriter", "WaveDetector", "WaveOptions", "ZoneMap", "arm_angles", "body_centre",
    "convert_joints", "fit_floor", "joint_names", "load_utkinect", "read_trajectory_log",
    "relative_positions", "is_waving", "posture", "fuse", "fuse_streams", "time_per_category",
    "hand_trajectories", "DetectedPerson", "PoseEstimator", "PoseEstimatorOptions", "default_pose_model_dir",
    "lift_keypoints", "pose_depth_offsets_m", "pose_keypoint_names", "roi_from_box",
    "skeleton_from_pose",
]

_POSTURE_NAMES = np.array(["unknown", "sitting", "standing"])


def _joints_array(joints, joint_set: str, name: str = "joints") -> np.ndarray:
    names = joint_names(joint_set)  # ValueError for an unknown joint set
    array = np.asarray(joints, dtype=np.float64)
    if array.ndim != 3 or array.shape[2] != 3 or array.shape[1] != len(names):
        raise ValueError(f"{name}: must be a (T, {len(names)}, 3) array for {joint_set}, got shape {array.shape}")
    return np.ascontiguousarray(array)


def _timestamps(count: int, fps: float) -> np.ndarray:
    fps = float(fps)
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps: must be a finite number > 0, got {fps}")
    return np.arange(count, dtype=np.float64) / fps


def is_waving(joints, joint_set: str = "kinect_v1", fps: float = 15.0, options: WaveOptions | None = None) -> np.ndarray:
    """Whether a hand is waving in each frame (report 001 F20 identifyTrajectory).

    The hand's offset from its shoulder in the body frame is cut into legs by zig-zags: lateral
    reversals of ``amplitude_m`` (0.30 m) with the hand ``raised_margin_m`` above the shoulder, and
    lateral reversals of ``forearm_amplitude_m`` (0.22 m) with the hand above the elbow and little
    vertical motion (forearm strokes). Legs of ``min_leg_s``..``max_leg_s`` (0.15-1.5 s) whose
    hands do not meet at the turn (clapping) are strokes; ``min_legs`` (3) in a row are a wave and
    all its frames are marked (docs/body.md; ``WaveOptions.zigzag_only()`` is the original rule).

    Parameters
    ----------
    joints : (T, J, 3) array in the order of ``joint_set`` (Kinect SDK v1 order for 'kinect_v1');
        NaN joints are not used.
    joint_set : 'kinect_v1' | 'kinect_v2' | 'upper_body'
    fps : frame rate of the rows (timestamps are ``arange(T) / fps``)

    Returns
    -------
    (T,) bool
    """
    array = _joints_array(joints, joint_set)
    times = _timestamps(array.shape[0], fps)
    if array.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    result = _body.detect_waving(array, times, joint_set, options if options is not None else WaveOptions())
    return result["waving"]


def posture(joints, joint_set: str = "kinect_v1", floor_y: float | None = None, fps: float = 15.0,
            options: PostureOptions | None = None) -> np.ndarray:
    """Sitting / standing per frame (thesis §6.7: head height above the floor, with hysteresis).

    Score = mean of the cues the frame has, each ``(value - mid) / scale``: head height above the
    floor over the stature (legs tracked) or in metres (upper body), knee and hip angles (legs
    tracked). Below -0.5 the posture becomes sitting, above +0.5 standing, in between it stays.

    Parameters
    ----------
    joints : (T, J, 3) array in the order of ``joint_set``
    joint_set : 'kinect_v1' | 'kinect_v2' | 'upper_body'
    floor_y : the floor's y (metres, y up); None fits a plane to the foot joints (or, when that
        fails, uses the lower foot of each frame)
    fps : frame rate (only the order of the frames matters here)

    Returns
    -------
    (T,) array of 'sitting' | 'standing' | 'unknown'
    """
    array = _joints_array(joints, joint_set)
    if array.shape[0] == 0:
        return np.zeros(0, dtype="<U8")
    opts = options if options is not None else PostureOptions()
    if floor_y is not None:
        floor_y = float(floor_y)
        if not np.isfinite(floor_y):
            raise ValueError(f"floor_y: must be finite, got {floor_y}")
        opts.floor_y = floor_y
    result = _body.classify_postures(array, _timestamps(array.shape[0], fps), joint_set, opts)
    return _POSTURE_NAMES[result["codes"]]


def fuse(bodies, world_from_sensor, joint_set: str = "kinect_v2", states=None,
         options: FusionOptions | None = None) -> list:
    """Fuses one instant seen by several sensors into persons in the world frame.

    Each sensor's bodies are moved by its ``world_from_sensor`` (``x_in_world = T * x_in_sensor``),
    associated across sensors by body centre, and fused joint by joint: weighted mean (tracked 1,
    inferred 0.25, times confidence), the joint farthest from the others rejected while it is more
    than ``disagreement_m`` (0.2 m) away, substitution where one sensor has the joint.

    Parameters
    ----------
    bodies : list with one entry per sensor: (B, J, 3) or (J, 3) joints in that sensor's frame
    world_from_sensor : list of RigidTransform or 4x4 matrices, one per sensor (e.g. from the rig file)
    states : None or a list of (B, J) uint8 tracking states per sensor (default: finite = tracked)

    Returns
    -------
    list of dicts, one per person: joints (J, 3), states, confidence, used_sensors (J,) bit masks
    (bit s: sensor s contributed), rejected_sensors, source_body_ids, substituted_joints, rejected_joints
    """
    names = joint_names(joint_set)
    if len(bodies) != len(world_from_sensor):
        raise ValueError(f"bodies: one entry per sensor ({len(world_from_sensor)}), got {len(bodies)}")
    prepared, prepared_states = [], []
    for k, entry in enumerate(bodies):
        array = np.asarray(entry, dtype=np.float64)
        if array.ndim == 2:
            array = array[None]
        if array.size == 0:
            array = np.zeros((0, len(names), 3))
        prepared.append(_joints_array(array, joint_set, f"bodies[{k}]"))
        s = None if states is None or states[k] is None else np.asarray(states[k], dtype=np.uint8).reshape(array.shape[:2])
        prepared_states.append(s)
    return _body.fuse_instant(prepared, prepared_states, list(world_from_sensor), joint_set,
                              options if options is not None else FusionOptions())


def fuse_streams(streams, world_from_sensor, times_s, joint_set: str = "kinect_v2",
                 options: FusionOptions | None = None) -> dict:
    """Fuses one body's streams from several sensors at the instants ``times_s``.

    Each stream (a dict with ``joints`` (T, J, 3), ``timestamps_s`` (T,), optional ``states``) is
    sampled at each instant: interpolated between the frames around it when they are at most
    ``max_interpolation_gap_s`` apart, else the nearest frame within ``max_time_offset_s``. Frames
    whose timestamp goes backwards are dropped and counted (``out_of_order_dropped`` per stream).

    Returns
    -------
    dict: joints (N, J, 3) of the first person (NaN where none), used_sensors / rejected_sensors (N, J)
    bit masks, persons (N,) persons found per instant, out_of_order_dropped (list per stream)
    """
    times = np.ascontiguousarray(np.asarray(times_s, dtype=np.float64))
    if times.ndim != 1 or not np.all(np.isfinite(times)):
        raise ValueError("times_s: must be a finite (N,) array")
    return _body.fuse_streams(list(streams), list(world_from_sensor), times, joint_set,
                              options if options is not None else FusionOptions())


def time_per_category(timestamps_s, categories, max_gap_s: float = 2.0) -> dict:
    """Seconds per category with the thesis's 2 s gap rule (thesis §6.7, Fig. 23).

    The interval from a frame to the next goes to the first frame's category unless it exceeds
    ``max_gap_s``; frames whose timestamp goes backwards are skipped and counted.

    Returns
    -------
    dict: seconds {category: s}, fractions, gaps_dropped, dropped_s, out_of_order_frames
    """
    times = np.asarray(timestamps_s, dtype=np.float64).ravel()
    labels = list(categories)
    if len(labels) != times.size:
        raise ValueError(f"categories: one per timestamp ({times.size}), got {len(labels)}")
    accounting = TimeAccounting(max_gap_s)
    for t, label in zip(times, labels):
        accounting.add(float(t), str(label))
    return {"seconds": dict(accounting.seconds), "fractions": dict(accounting.fractions),
            "gaps_dropped": accounting.gaps_dropped, "dropped_s": accounting.dropped_s,
            "out_of_order_frames": accounting.out_of_order_frames}


def hand_trajectories(joints, joint_set: str = "kinect_v1") -> dict:
    """getHands (F9) / trackHand (F24): the left and right hand over time, (T, 3) each (NaN when lost)."""
    array = _joints_array(joints, joint_set)
    names = joint_names(joint_set)
    return {"left": array[:, names.index("HandLeft")].copy(), "right": array[:, names.index("HandRight")].copy()}


from . import _pickling  # noqa: E402  (results and models pickle)
_pickling.register_options(*_pickling.options_classes(globals()))
