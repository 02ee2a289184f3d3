"""Ground truth of every primitive at one instant, in the primitives' layouts (docs/primitives.md)
plus a ``valid`` column: one log per primitive, ``ground_truth/<name>.csv`` in the session."""
from __future__ import annotations

from typing import Dict, List, Tuple

import numpy as np

from . import rig, scenario
from .scenario import WorldTruth

__all__ = [
    "people_row", "rows",
]


XYZ = ["x_m", "y_m", "z_m"]


def _arm_angles_deg(joints: np.ndarray) -> List[float]:
    """F2's definition (docs/primitives.md), computed here independently of the C++ primitive."""
    up = scenario.UP
    right = joints[6] - joints[2]
    right = right - right.dot(up) * up
    right /= np.linalg.norm(right)
    forward = np.cross(up, right)
    out = []
    for shoulder, elbow, outward in ((2, 3, -right), (6, 7, right)):
        arm = joints[elbow] - joints[shoulder]
        elevation = np.arctan2(np.linalg.norm(np.cross(arm, -up)), arm.dot(-up))
        azimuth = np.arctan2(arm.dot(forward), arm.dot(outward))
        out += [np.degrees(elevation), np.degrees(azimuth)]
    return out


def rows(truth: WorldTruth, face_hidden=None) -> Dict[str, Tuple[List[str], List[float]]]:
    """name -> (columns, values). `face_hidden` (two-person sessions): per camera, whether another
    person's head hides the child's face from it; the selected camera is then the most frontal of
    those that see the face (the cameras that do not see it cannot be selected: report 001 §5.1
    scores the cameras in which the face is detected), and selectedCamera gains one
    ``child_face_hidden_camera<k>`` column per camera."""
    angles = scenario.frontal_angles_deg(truth)
    selectable = [a if face_hidden is None or not face_hidden[k] else np.inf for k, a in enumerate(angles)]
    selected = int(np.argmin(selectable if np.isfinite(min(selectable)) else angles))
    robot = scenario.ROBOT_HEAD - truth.gaze_origin
    to_robot_deg = float(np.degrees(np.arctan2(np.linalg.norm(np.cross(truth.gaze_direction, robot)),
                                               truth.gaze_direction.dot(robot))))
    forward = truth.world_from_head[:, 2]
    # F11: the head ray on the table plane.
    head_on_table, head_on_table_valid = [np.nan] * 3, 0.0
    if forward[1] < -1e-6:
        s = (scenario.TABLE_Y - truth.head_centre[1]) / forward[1]
        head_on_table, head_on_table_valid = list(truth.head_centre + s * forward), 1.0
    # Object locations are the centres of the toys' top faces: what the top Kinect's blob + depth
    # measures (report 001 §3.3), and what a tracker of it can be scored against.
    top = np.array([0.0, scenario.TOY_SIZE_M / 2, 0.0])
    left_toy, right_toy = truth.toys[0] + top, truth.toys[1] + top
    out = {
        "selectedCamera": (["camera_id", "state", "frontal_angle_camera0_deg", "frontal_angle_camera1_deg",
                            "frontal_angle_camera2_deg"], [selected, 1.0] + angles),
        "checkMutualGaze": (["state", "angle_to_robot_deg"], [1.0 if truth.eye_target == "robot" else 0.0, to_robot_deg]),
        "getArmAngle": (["left_elevation_deg", "left_azimuth_deg", "right_elevation_deg", "right_azimuth_deg", "valid"],
                        _arm_angles_deg(truth.joints) + [1.0]),
        "getBody": (XYZ + ["valid"], list(truth.joints[[0, 2, 6]].mean(axis=0)) + [1.0]),
        "getBodyPose": ([f"{name}_{c}" for name in ("shoulder_centre", "head", "left_shoulder", "left_elbow",
                                                    "left_wrist", "left_hand", "right_shoulder", "right_elbow",
                                                    "right_wrist", "right_hand") for c in "xyz"] + ["valid"],
                        list(truth.joints.reshape(-1)) + [1.0]),
        "getEyeGaze": (XYZ + ["origin_x_m", "origin_y_m", "origin_z_m", "valid"],
                       list(truth.gaze_direction) + list(truth.gaze_origin) + [1.0]),
        "getEyes": (["left_x_m", "left_y_m", "left_z_m", "right_x_m", "right_y_m", "right_z_m", "valid"],
                    list(truth.pupils["left"]) + list(truth.pupils["right"]) + [1.0]),
        "getFaces": (["n"] + XYZ, [1.0] + list(truth.face_point)),
        "getHands": (["left_x_m", "left_y_m", "left_z_m", "right_x_m", "right_y_m", "right_z_m", "valid"],
                     list(truth.joints[5]) + list(truth.joints[9]) + [1.0]),
        "getHead": (XYZ + ["valid"], list(truth.head_centre) + [1.0]),
        "getHeadGaze": (XYZ + ["valid"], list(forward) + [1.0]),
        "getHeadGazeOnTable": (XYZ + ["valid"], head_on_table + [head_on_table_valid]),
        "getObjects": (["o1_x_m", "o1_y_m", "o1_z_m", "o1_state", "o2_x_m", "o2_y_m", "o2_z_m", "o2_state"],
                       list(left_toy) + [1.0] + list(right_toy) + [1.0]),
        "getObjectTableDistance": (["o1_m", "o2_m"],
                                   [left_toy[1] - scenario.TABLE_Y, right_toy[1] - scenario.TABLE_Y]),
        "getGripLocation": (XYZ + ["valid"], (list(truth.grip_location + top) + [1.0]) if truth.grip_location is not None
                            else [np.nan] * 3 + [0.0]),
        "getSoundDirection": (["horizontal_deg", "vertical_deg", "valid"],
                              (list(truth.sound) + [1.0]) if truth.sound else [np.nan, np.nan, 0.0]),
        "identifyTrajectory": (["state"], [1.0 if truth.waving else 0.0]),
        "identifyFace": (["face_id"], [0.0]),
        "identifyFaceExpression": (["expression_id"], [0.0]),
        "trackFace": (XYZ, list(truth.face_point)),
        "trackObject": (["id0_x_m", "id0_y_m", "id0_z_m", "id1_x_m", "id1_y_m", "id1_z_m", "id0_lifted"],
                        list(left_toy) + list(right_toy) + [1.0 if truth.toy_lifted[0] else 0.0]),
        "trackHand": (["left_x_m", "left_y_m", "left_z_m", "right_x_m", "right_y_m", "right_z_m"],
                      list(truth.joints[5]) + list(truth.joints[9])),
        "headPose": (["r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22"],
                     list(truth.world_from_head.reshape(-1))),
    }
    if face_hidden is not None:
        cols, vals = out["selectedCamera"]
        out["selectedCamera"] = (cols + [f"child_face_hidden_camera{k}" for k in range(len(face_hidden))],
                                 vals + [1.0 if h else 0.0 for h in face_hidden])
    return {name: (cols, [float(v) for v in vals]) for name, (cols, vals) in out.items()}


def people_row(child: WorldTruth, adult, body_ids, child_hidden, adult_hidden) -> Tuple[List[str], List[float]]:
    """ground_truth/people of a two-person session: each person's head centre and torso (the shoulder
    centre, what the runner's people:o gives as the torso) in the world, the front Kinect's body id
    (-1 while the tracker has lost the body) and how many of its 10 joints are hidden."""
    columns, values = [], []
    for name, head, torso, hidden in (("child", child.head_centre, child.joints[0], child_hidden),
                                      ("therapist", adult.head_centre, adult.joints[0], adult_hidden)):
        columns += [f"{name}_head_{c}" for c in XYZ] + [f"{name}_torso_{c}" for c in XYZ]
        columns += [f"{name}_kinect0_body_id", f"{name}_kinect0_hidden_joints"]
        body_id = body_ids[name]
        values += list(head) + list(torso) + [float(-1 if body_id is None else body_id), float(np.sum(hidden))]
    return columns, [float(v) for v in values]
