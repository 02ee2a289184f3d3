"""The scripted scenario: what the child, the toys and the sounds do at every instant.

A 20 s script (repeated for longer sessions) in the world frame of docs/world.md:
the child's head sways and turns to scripted targets (robot head, toys, cameras), the eyes look
at their own targets, the left hand picks toy A up and puts it back, the right hand waves, and
sounds come from scripted directions. `state_at(t)` is the ground truth of every primitive.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Dict, List, Optional, Tuple

import numpy as np

from . import render, rig

__all__ = [
    "WorldTruth", "eyes_in_head", "frontal_angles_deg", "posed_face", "pupil_distance_m", "state_at",
]


UP = np.array([0.0, 1.0, 0.0])
HEAD_CENTRE = np.array([0.05, 0.33, 0.90])   # where the cameras' axes meet (rig.py)
HEAD_RADIUS_M = 0.09
FACE_FORWARD_M = render.FACE_FORWARD_M       # the eyes' plane in front of the head centre
TABLE_Y = -0.05                              # table top (the Kinect0 stands on it)
TABLE_X = (-0.45, 0.45)
TABLE_Z = (0.25, 0.70)
TOY_SIZE_M = 0.06
TOY_REST = {0: np.array([-0.15, TABLE_Y + TOY_SIZE_M / 2, 0.52]),   # toy A, the child's left
            1: np.array([0.16, TABLE_Y + TOY_SIZE_M / 2, 0.50])}    # toy B, the child's right
TOY_COLOURS_BGR = {0: (40, 40, 200), 1: (190, 80, 30)}
ROBOT_HEAD = np.array([0.0, 0.35, -0.25])
SCRIPT_S = 20.0

# (start_s, head target, eye target): eyes may differ from the head (gaze = head pose + eye angles).
TARGETS: List[Tuple[float, str, str]] = [
    (0.0, "robot", "robot"),
    (3.0, "camera1", "camera1"),
    (5.5, "toyA", "toyA"),
    (7.0, "hand_left", "hand_left"),
    (11.0, "camera2", "camera2"),
    (13.5, "camera0", "robot"),
    (15.5, "toyB", "toyB"),
    (17.5, "robot", "robot"),
]
# Sound events: (start_s, duration_s, azimuth_deg); azimuth > 0 = the child's right (world +x).
SOUNDS = [(1.0, 0.6, -30.0), (4.0, 0.6, 0.0), (6.5, 0.6, 25.0), (9.5, 0.6, -12.0), (12.5, 0.6, 40.0),
          (16.0, 0.6, -55.0), (18.5, 0.6, 8.0)]
REACH = (7.0, 8.0, 10.0, 11.0, 12.0)   # reach starts, grasp, lift ends/put down starts, released, retracted
WAVE = (13.0, 15.5)                    # right hand waves
TRANSITION_S = 0.4


@dataclass
class WorldTruth:
    t: float
    head_centre: np.ndarray
    world_from_head: np.ndarray               # 3x3, columns: child's right, down, forward
    gaze_origin: np.ndarray
    gaze_direction: np.ndarray
    eyeball_centres: Dict[str, np.ndarray]    # "left", "right"
    pupils: Dict[str, np.ndarray]
    face_point: np.ndarray
    joints: np.ndarray                        # (10, 3) world
    toys: Dict[int, np.ndarray]
    toy_lifted: Dict[int, bool]
    sound: Optional[Tuple[float, float]]      # (azimuth_deg, elevation_deg) while a sound plays
    head_target: str
    eye_target: str
    waving: bool
    grip_location: Optional[np.ndarray] = None
    extras: Dict[str, float] = field(default_factory=dict)


def _smooth(x: float) -> float:
    x = min(max(x, 0.0), 1.0)
    return x * x * (3 - 2 * x)


def _rotation_facing(forward: np.ndarray) -> np.ndarray:
    z = forward / np.linalg.norm(forward)
    y = -(UP - UP.dot(z) * z)
    y /= np.linalg.norm(y)
    x = np.cross(y, z)
    return np.column_stack([x, y, z])


def _texture_to_head(u: float, v: float) -> np.ndarray:
    """A texture point (render.FACE_TEXTURE pixels) -> the face surface in the head frame (metres)."""
    return render.texture_to_head(u, v)


def eyes_in_head() -> Dict[str, np.ndarray]:
    return {side: _texture_to_head(*render.EYE_CENTRES_PX[side]) for side in ("left", "right")}


EYEBALL_RADIUS_M = 0.012


def posed_face(world_from_head: np.ndarray, head_centre: np.ndarray) -> SimpleNamespace:
    """The face alone at a given pose, looking straight ahead: what render.draw_face takes (head
    centre and rotation, pupils, eyeball centres, the face point that decides visibility). For
    rendering a face at chosen angles outside a session (scripts/eval-head-pose-sim, tests)."""
    R, head = np.asarray(world_from_head, np.float64), np.asarray(head_centre, np.float64)
    pupils = {side: head + R @ eye for side, eye in eyes_in_head().items()}
    eyeballs = {side: pupil - EYEBALL_RADIUS_M * R[:, 2] for side, pupil in pupils.items()}
    return SimpleNamespace(head_centre=head, world_from_head=R, pupils=pupils, eyeball_centres=eyeballs,
                           face_point=head + R @ render.texture_to_head(*render.FACE_BOX_CENTRE_PX))


def pupil_distance_m() -> float:
    """The rendered child's interpupillary distance (what the runner's --pupil-distance takes)."""
    eyes = eyes_in_head()
    return float(np.linalg.norm(eyes["left"] - eyes["right"]))


def _toy_and_hand(t: float, shoulder_left: np.ndarray):
    """Toy A positions and the left hand during the reach; None for the hand outside it."""
    toys = {k: v.copy() for k, v in TOY_REST.items()}
    lifted = {0: False, 1: False}
    start, grasp, lifted_end, released, retracted = REACH
    rest_hand = shoulder_left + np.array([0.0, -0.35, -0.12])
    toy_top = TOY_REST[0] + np.array([0, TOY_SIZE_M / 2 + 0.01, 0])
    hand = None
    if start <= t < grasp:
        hand = rest_hand + _smooth((t - start) / (grasp - start)) * (toy_top - rest_hand)
    elif grasp <= t < released:
        # Up 15 cm and 8 cm towards the child, then back down.
        mid = 0.5 * (grasp + released)
        a = _smooth((t - grasp) / (mid - grasp)) if t < mid else _smooth((released - t) / (released - mid))
        offset = a * np.array([0.0, 0.15, 0.08])
        toys[0] = TOY_REST[0] + offset
        lifted[0] = offset[1] > 0.03
        hand = toy_top + offset
    elif released <= t < retracted:
        hand = toy_top + _smooth((t - released) / (retracted - released)) * (rest_hand - toy_top)
    return toys, lifted, hand


def _arm(shoulder: np.ndarray, elevation: float, azimuth: float, outward: np.ndarray, forward: np.ndarray,
         length: float = 0.24) -> np.ndarray:
    """The elbow for upper-arm angles of the F2 definition (docs/primitives.md)."""
    d = -np.cos(elevation) * UP + np.sin(elevation) * (np.cos(azimuth) * outward + np.sin(azimuth) * forward)
    return shoulder + length * d


def _skeleton(t: float, head_centre: np.ndarray):
    """(10, 3) joints in report 001 order, waving flag, toys, lifted, and the left hand target."""
    right = np.array([1.0, 0, 0])
    forward = np.array([0, 0, -1.0])
    shoulder_centre = head_centre + np.array([0.0, -0.24, 0.03])
    ls = shoulder_centre - 0.15 * right
    rs = shoulder_centre + 0.15 * right
    toys, lifted, left_hand_target = _toy_and_hand(t, ls)
    joints = np.zeros((10, 3))
    joints[0], joints[1], joints[2], joints[6] = shoulder_centre, head_centre, ls, rs
    # Left arm: resting, or reaching for toy A (upper arm points towards the hand target).
    if left_hand_target is None:
        le = _arm(ls, np.radians(20), np.radians(60), -right, forward)
        lw = le + np.array([0.0, -0.02, -0.22])
    else:
        d = left_hand_target - ls
        le = ls + 0.24 * (0.5 * d / np.linalg.norm(d) + 0.5 * np.array([0, -1.0, 0]))
        lw = left_hand_target - 0.06 * d / np.linalg.norm(d)
    lh = lw + 0.06 * (lw - le) / np.linalg.norm(lw - le) if left_hand_target is None else left_hand_target
    # Right arm: resting, or waving (upper arm out and up, forearm up, hand sideways at 1.5 Hz).
    waving = WAVE[0] <= t < WAVE[1]
    if waving:
        ramp = _smooth((t - WAVE[0]) / 0.4) * _smooth((WAVE[1] - t) / 0.4)
        re = _arm(rs, np.radians(20 + 75 * ramp), np.radians(20), right, forward)
        sway = 0.11 * ramp * np.sin(2 * np.pi * 1.5 * (t - WAVE[0]))
        rw = re + np.array([sway, 0.20 * ramp - 0.2 * (1 - ramp), -0.03])
    else:
        re = _arm(rs, np.radians(20), np.radians(60), right, forward)
        rw = re + np.array([0.0, -0.02, -0.22])
    rh = rw + 0.06 * (rw - re) / np.linalg.norm(rw - re)
    joints[3], joints[4], joints[5] = le, lw, lh
    joints[7], joints[8], joints[9] = re, rw, rh
    # "Waving" ground truth: the steady part of the wave (the F20 window needs a few reversals).
    return joints, waving and (t - WAVE[0]) > 1.0, toys, lifted


def _target_point(name: str, joints: np.ndarray, toys) -> np.ndarray:
    poses = rig.world_from_sensor()
    if name == "robot":
        return ROBOT_HEAD
    if name in poses:
        return poses[name][:3, 3]
    if name == "toyA":
        return toys[0]
    if name == "toyB":
        return toys[1]
    if name == "hand_left":
        return joints[5]
    raise ValueError(f"target: unknown scripted target {name!r}")


def _blended_target(t: float, which: int, joints, toys) -> Tuple[np.ndarray, str]:
    index = max(i for i, entry in enumerate(TARGETS) if entry[0] <= t)
    name = TARGETS[index][which]
    point = _target_point(name, joints, toys)
    if index > 0 and t - TARGETS[index][0] < TRANSITION_S:
        previous = _target_point(TARGETS[index - 1][which], joints, toys)
        a = _smooth((t - TARGETS[index][0]) / TRANSITION_S)
        point = previous + a * (point - previous)
    return point, name


def state_at(t_session: float) -> WorldTruth:
    """The ground truth at a session time (the 20 s script repeats)."""
    t = t_session % SCRIPT_S
    sway = np.array([0.015 * np.sin(2 * np.pi * 0.13 * t_session), 0.008 * np.sin(2 * np.pi * 0.21 * t_session),
                     0.01 * np.sin(2 * np.pi * 0.07 * t_session)])
    head = HEAD_CENTRE + sway
    joints, waving, toys, lifted = _skeleton(t, head)
    head_target, head_name = _blended_target(t, 1, joints, toys)
    eye_target, eye_name = _blended_target(t, 2, joints, toys)
    R = _rotation_facing(head_target - head)
    face_point = head + R @ _texture_to_head(*render.FACE_BOX_CENTRE_PX)
    eyeballs, pupils = {}, {}
    for side, p_head in eyes_in_head().items():
        on_surface = head + R @ p_head
        centre = on_surface - EYEBALL_RADIUS_M * R[:, 2]
        direction = eye_target - centre
        direction /= np.linalg.norm(direction)
        eyeballs[side] = centre
        pupils[side] = centre + EYEBALL_RADIUS_M * direction
    origin = 0.5 * (pupils["left"] + pupils["right"])
    gaze = eye_target - origin
    gaze /= np.linalg.norm(gaze)
    sound = None
    for start, duration, azimuth in SOUNDS:
        if start <= t < start + duration:
            sound = (azimuth, 0.0)
    grip = None
    if REACH[1] <= t:
        grip = TOY_REST[0].copy()
    return WorldTruth(t=t_session, head_centre=head, world_from_head=R, gaze_origin=origin, gaze_direction=gaze,
                      eyeball_centres=eyeballs, pupils=pupils, face_point=face_point, joints=joints, toys=toys,
                      toy_lifted=lifted, sound=sound, head_target=head_name, eye_target=eye_name, waving=waving,
                      grip_location=grip)


def frontal_angles_deg(truth: WorldTruth) -> List[float]:
    """Angle between the face's forward axis and the ray to each camera (report 001 §3.1: the most
    frontal camera has the smallest angle)."""
    poses = rig.world_from_sensor()
    forward = truth.world_from_head[:, 2]
    out = []
    for name in rig.CAMERAS:
        to_camera = poses[name][:3, 3] - truth.face_point
        out.append(float(np.degrees(np.arctan2(np.linalg.norm(np.cross(forward, to_camera)), forward.dot(to_camera)))))
    return out
