"""The second person of a two-person session (``simulate(..., people=2)``): a therapist seated at the
table beside the child, and what the front Kinect's skeleton tracker makes of the two of them.

The therapist (an adult: shoulders 0.38 m wide, head 0.26 m above the shoulder centre) sits 0.72 m
to the child's left (world -x), facing the table, and follows a 20 s script of her own:

- 0-2.5 s seated, swaying a little, looking at the child;
- 2.5-5.8 s leans in to the table and reaches it with her right hand beside toy A, then sits back;
- 8.5-15 s stands up (8.5-9.5), walks behind the child to its right (9.5-11.5, 0.45 m behind it),
  stands there, walks back (12-14) and sits down (14-15); behind the child she is hidden from the
  front Kinect by the child;
- 16-19 s leans across in front of the child towards toy B (16-17), holds (17-18), sits back
  (18-19): between the front Kinect and the child, hiding the child's head and torso for about 1 s.

Occlusion (what a Kinect SDK does, seen from the front Kinect0): every joint of one person whose
line of sight passes through the other's body (head sphere, torso and limb capsules) is occluded
and "inferred" (written with ``INFERRED_NOISE_M`` of noise instead of 1 cm: the session format
takes no NaN in a tracked body); a body whose shoulder centre or half of whose joints are hidden is
not tracked (left out of the skeleton stream). A lost body is found again after it has been visible for
``REACQUIRE_S`` and gets a new body id, as the SDK's tracking ids do, so the runner has to keep
identities itself.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np

from . import scenario

__all__ = [
    "KinectBodies", "TherapistTruth", "child_volumes", "hidden", "occluded", "state_at",
    "therapist_volumes",
]


UP = scenario.UP
SEAT_SHOULDER_CENTRE = np.array([-0.67, 0.17, 0.88])
STANDING_RISE_M = 0.40
HEAD_ABOVE_SHOULDERS_M = 0.26
HALF_SHOULDERS_M = 0.19
TORSO_LENGTH_M = 0.48
HEAD_RADIUS_M = 0.10
TORSO_RADIUS_M = 0.15
LIMB_RADIUS_M = 0.045
UPPER_ARM_M, FOREARM_M, HAND_M = 0.29, 0.26, 0.08
# The child's body volumes for the occlusion test (its Kinect0 depth keeps its own spheres).
CHILD_TORSO_LENGTH_M = 0.34
CHILD_TORSO_RADIUS_M = 0.12
CHILD_LIMB_RADIUS_M = 0.035

TABLE_CENTRE = np.array([0.0, scenario.TABLE_Y, 0.475])
#: Where the therapist's right hand goes on the table (beside toy A), and the lean across.
REACH_POINT = np.array([-0.33, scenario.TABLE_Y + 0.03, 0.48])
ACROSS_POINT = np.array([0.10, scenario.TABLE_Y + 0.06, 0.45])
# Lean of the shoulder centre from the seat (world offsets, metres) at the two lean peaks.
LEAN_IN = np.array([0.16, -0.07, -0.14])
LEAN_ACROSS = np.array([0.56, -0.12, -0.25])
# The walk behind the child (x, z waypoints, standing).
WALK = [(-0.67, 0.88), (-0.50, 1.36), (0.05, 1.40), (0.62, 1.34)]
REACQUIRE_S = 0.3
#: An occluded joint of a body the SDK still tracks is inferred (its position guessed from the rest
#: of the body): written with this noise per axis instead of 1 cm (a tracked body takes no NaN in
#: the session format).
INFERRED_NOISE_M = 0.04


@dataclass
class TherapistTruth:
    joints: np.ndarray          # (10, 3) world, report 001 order
    head_centre: np.ndarray
    world_from_head: np.ndarray
    hip: np.ndarray             # bottom of the torso capsule


def _smooth(x: float) -> float:
    return scenario._smooth(x)


def _bump(t: float, start: float, up_end: float, down_start: float, end: float) -> float:
    """0 before start, rising to 1 by up_end, 1 until down_start, back to 0 at end."""
    if t < start or t >= end:
        return 0.0
    if t < up_end:
        return _smooth((t - start) / (up_end - start))
    if t < down_start:
        return 1.0
    return _smooth((end - t) / (end - down_start))


def _path_point(s: float) -> np.ndarray:
    """Position (x, z) along the walk, s in [0, 1] by arc length."""
    points = np.array(WALK, float)
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    d = _smooth(s) * lengths.sum()
    for k, length in enumerate(lengths):
        if d <= length or k == len(lengths) - 1:
            return points[k] + min(d / length, 1.0) * (points[k + 1] - points[k])
        d -= length
    return points[-1]


def _walk_xz(t: float) -> np.ndarray:
    """Where she is (x, z) at script time t: the seat, the walk behind the child and back."""
    if 9.5 <= t < 11.5:
        return _path_point((t - 9.5) / 2.0)
    if 11.5 <= t < 12.0:
        return np.array(WALK[-1], float)
    if 12.0 <= t < 14.0:
        return _path_point(1.0 - (t - 12.0) / 2.0)
    return np.array(WALK[0], float)


def _reach(shoulder: np.ndarray, target: np.ndarray, rest_elbow: np.ndarray, rest_wrist: np.ndarray, a: float):
    """Elbow, wrist, hand of an arm blended from rest (a = 0) to the hand on `target` (a = 1)."""
    d = target - shoulder
    distance = np.linalg.norm(d)
    d /= distance
    reach = min(distance, UPPER_ARM_M + FOREARM_M + HAND_M - 1e-3)
    # Elbow bent downwards in the plane of the arm and the vertical (law of cosines on the two bones).
    arm = min(reach - HAND_M, UPPER_ARM_M + FOREARM_M - 1e-3)
    cos_a = (UPPER_ARM_M ** 2 + arm ** 2 - FOREARM_M ** 2) / (2 * UPPER_ARM_M * arm)
    side = -(UP - UP.dot(d) * d)
    side = side / np.linalg.norm(side) if np.linalg.norm(side) > 1e-9 else np.array([0.0, -1.0, 0.0])
    elbow = shoulder + UPPER_ARM_M * (cos_a * d + np.sqrt(max(1 - cos_a ** 2, 0)) * side)
    wrist = shoulder + arm * d
    hand = wrist + HAND_M * d
    rest_hand = rest_wrist + HAND_M * (rest_wrist - rest_elbow) / np.linalg.norm(rest_wrist - rest_elbow)
    return (rest_elbow + a * (elbow - rest_elbow), rest_wrist + a * (wrist - rest_wrist),
            rest_hand + a * (hand - rest_hand))


def state_at(t_session: float, child_head: np.ndarray) -> TherapistTruth:
    """The therapist at a session time (her 20 s script repeats with the child's)."""
    t = t_session % scenario.SCRIPT_S
    sway = np.array([0.012 * np.sin(2 * np.pi * 0.11 * t_session + 1.0), 0.0,
                     0.01 * np.sin(2 * np.pi * 0.17 * t_session + 2.0)])
    # Standing (rise) and where she is on the walk.
    rise = _bump(t, 8.5, 9.5, 14.0, 15.0)
    xz = _walk_xz(t)
    base = np.array([xz[0], SEAT_SHOULDER_CENTRE[1] + STANDING_RISE_M * rise, xz[1]])
    lean_in = _bump(t, 2.5, 3.5, 4.8, 5.8)
    lean_across = _bump(t, 16.0, 17.0, 18.0, 19.0)
    shoulder_centre = base + sway + lean_in * LEAN_IN + lean_across * LEAN_ACROSS
    # Facing: the table seated; the direction of the walk while walking.
    step = _walk_xz(t + 0.05) - xz
    walking = bool(np.linalg.norm(step) > 5e-3)
    if walking:
        facing = np.array([step[0], 0.0, step[1]])
    else:
        facing = TABLE_CENTRE - shoulder_centre
    facing[1] = 0.0
    facing /= np.linalg.norm(facing)
    right = np.cross(facing, UP)
    # The torso tilts towards the lean (hips stay on the chair).
    hip_seated = np.array([base[0], base[1] - TORSO_LENGTH_M, base[2]]) + 0.08 * (-facing)
    spine = shoulder_centre - hip_seated
    spine /= np.linalg.norm(spine)
    hip = shoulder_centre - TORSO_LENGTH_M * spine
    head = shoulder_centre + HEAD_ABOVE_SHOULDERS_M * spine
    ls, rs = shoulder_centre - HALF_SHOULDERS_M * right, shoulder_centre + HALF_SHOULDERS_M * right
    down = -spine
    joints = np.zeros((10, 3))
    joints[0], joints[1], joints[2], joints[6] = shoulder_centre, head, ls, rs
    arms = {}
    for side, shoulder, outward in (("left", ls, -right), ("right", rs, right)):
        elbow = shoulder + UPPER_ARM_M * (0.93 * down + 0.2 * facing + 0.1 * outward)
        wrist = elbow + FOREARM_M * (0.35 * down + 0.93 * facing)
        arms[side] = (elbow, wrist)
    target = None
    a = 0.0
    reach = _bump(t, 3.3, 4.2, 4.8, 5.6)
    if reach > 0:
        target, a = REACH_POINT, reach
    across = _bump(t, 16.3, 17.0, 18.0, 18.7)
    if across > 0:
        target, a = ACROSS_POINT, across
    le, lw = arms["left"]
    lh = lw + HAND_M * (lw - le) / np.linalg.norm(lw - le)
    if target is not None:
        re, rw, rh = _reach(rs, target, *arms["right"], a)
    else:
        re, rw = arms["right"]
        rh = rw + HAND_M * (rw - re) / np.linalg.norm(rw - re)
    joints[3], joints[4], joints[5] = le, lw, lh
    joints[7], joints[8], joints[9] = re, rw, rh
    # She looks at the child, at her hand while reaching, ahead while walking.
    look = child_head if target is None else joints[9]
    if walking:
        look = head + np.array([facing[0], -0.2, facing[2]])
    R = scenario._rotation_facing(look - head)
    return TherapistTruth(joints=joints, head_centre=head, world_from_head=R, hip=hip)


# --- what the front Kinect's tracker sees ------------------------------------------------------

def _volumes(joints: np.ndarray, head: np.ndarray, hip: np.ndarray, head_r: float, torso_r: float,
             limb_r: float) -> List[Tuple[np.ndarray, np.ndarray, float]]:
    """Capsules (a, b, radius) of a body; a sphere is a capsule with a == b."""
    caps = [(head, head, head_r), (joints[0], hip, torso_r)]
    for chain in ((2, 3, 4, 5), (6, 7, 8, 9)):
        for p, q in zip(chain[:-1], chain[1:]):
            caps.append((joints[p], joints[q], limb_r))
    return caps


def child_volumes(joints: np.ndarray) -> List[Tuple[np.ndarray, np.ndarray, float]]:
    hip = joints[0] - CHILD_TORSO_LENGTH_M * UP
    return _volumes(joints, joints[1], hip, scenario.HEAD_RADIUS_M, CHILD_TORSO_RADIUS_M, CHILD_LIMB_RADIUS_M)


def therapist_volumes(truth: TherapistTruth) -> List[Tuple[np.ndarray, np.ndarray, float]]:
    return _volumes(truth.joints, truth.head_centre, truth.hip, HEAD_RADIUS_M, TORSO_RADIUS_M, LIMB_RADIUS_M)


def occluded(sensor: np.ndarray, joints: np.ndarray, others: List[Tuple[np.ndarray, np.ndarray, float]],
             margin_m: float = 0.05, samples: int = 64) -> np.ndarray:
    """(10,) bool: which joints' lines of sight from `sensor` pass through another body's capsules
    (closer to the sensor than the joint by more than `margin_m`)."""
    s = np.linspace(0.0, 1.0, samples)
    out = np.zeros(len(joints), bool)
    for j, p in enumerate(joints):
        length = np.linalg.norm(p - sensor)
        keep = s * length < length - margin_m
        points = sensor + np.outer(s[keep], p - sensor)
        for a, b, r in others:
            ab = b - a
            denom = ab.dot(ab)
            u = np.zeros(len(points)) if denom < 1e-12 else np.clip((points - a) @ ab / denom, 0.0, 1.0)
            nearest = a + np.outer(u, ab)
            if np.any(np.linalg.norm(points - nearest, axis=1) < r):
                out[j] = True
                break
    return out


def hidden(mask: np.ndarray) -> bool:
    """A body the SDK stops tracking: its shoulder centre or half of its joints hidden."""
    return bool(mask[0] or mask.sum() >= len(mask) // 2)


class KinectBodies:
    """The skeleton tracker's body ids over a session: a body keeps its id while it is tracked; a
    lost one is found again after REACQUIRE_S of being visible, under a new id."""

    def __init__(self, names=("child", "therapist")):
        self.next_id = 1
        self.ids: Dict[str, Optional[int]] = {}
        self.visible_since: Dict[str, Optional[float]] = {}
        for name in names:
            self.ids[name] = self._new_id()
            self.visible_since[name] = 0.0

    def _new_id(self) -> int:
        i = self.next_id
        self.next_id += 1
        return i

    def update(self, t: float, name: str, is_hidden: bool) -> Optional[int]:
        """The body id of `name` at `t`, or None while it is not tracked."""
        if is_hidden:
            self.ids[name] = None
            self.visible_since[name] = None
            return None
        if self.ids[name] is None:
            if self.visible_since[name] is None:
                self.visible_since[name] = t
            if t - self.visible_since[name] + 1e-9 < REACQUIRE_S:
                return None
            self.ids[name] = self._new_id()
        return self.ids[name]
