"""The pose network and the lifting on real people standing in the simulated rig (docs/body-pose.md,
"On the simulator's rig").

Each annotated person of ../shared/data/people with both shoulders annotated stands as a billboard
(:mod:`rigsense.sim.bodies`) at a few places in front of the front Kinect (DREAM's 640x480); the
Kinect's rendered colour goes through ``body.PoseEstimator.detect``, the detection whose shoulder
midpoint is nearest the truth's (within one shoulder width) is the person's, its keypoints are
lifted with the rendered depth (``body.lift_keypoints``, zero surface offsets: a billboard's joints
lie on its surface) and moved into the world by the rig's pose, and each annotated arm joint
(shoulders, elbows, wrists) that the Kinect sees (nothing nearer at its pixel: the table hides some
wrists) is scored by its 3-D distance to the truth.

``python -m rigsense.eval_sim_bodies [PEOPLE_DIR] [--json]`` prints the table (scripts/eval-sim-bodies).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import cv2
import numpy as np

from . import eval_body_pose
from .sim import bodies, render, rig, scenario

__all__ = ["ARM_JOINTS", "PLACEMENTS", "evaluate", "format_table", "main", "people_to_place", "summary"]

ARM_JOINTS = ["left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist"]

#: name -> (shoulder centre in the world, yaw in degrees from facing the Kinect): the child's seat
#: (0.9 m from the Kinect), the same turned, the therapist's place beside it, and standing at 2 m.
PLACEMENTS = {
    "seat": (scenario.HEAD_CENTRE - 0.22 * scenario.UP, 0.0),
    "seat, turned 30 deg": (scenario.HEAD_CENTRE - 0.22 * scenario.UP, 30.0),
    "beside": (scenario.HEAD_CENTRE - 0.22 * scenario.UP + np.array([0.55, 0.0, 0.35]), -20.0),
    "standing, 2 m": (np.array([0.0, 0.15, 2.0]), 0.0),
}


def people_to_place(people_dir: Path):
    """(image, person) of every annotated person with both shoulders."""
    out = []
    for image in eval_body_pose.load(Path(people_dir)):
        for person in image.people:
            if "left_shoulder" in person.joints and "right_shoulder" in person.joints:
                out.append((image, person))
    return out


def evaluate(people_dir: Path, placements: Optional[Dict[str, tuple]] = None, variant: str = "full",
             limit: Optional[int] = None, detector_tiles: bool = False, detection_passes: int = 1) -> List[dict]:
    """One row per (person, placement): detected, the arm joints scored, their 3-D errors (cm).
    `variant`, `detector_tiles`, `detection_passes`: the PoseEstimator's (docs/body-pose.md)."""
    from . import body
    placements = PLACEMENTS if placements is None else placements
    rig.set_scale(2)
    try:
        options = body.PoseEstimatorOptions()
        options.model_dir = body.default_pose_model_dir()
        options.variant = variant
        options.detector_tiles = detector_tiles
        options.detection_passes = detection_passes
        estimator = body.PoseEstimator(options)
        K = rig.intrinsics("kinect0")
        world_from_sensor = rig.world_from_sensor()["kinect0"]
        kinect = world_from_sensor[:3, 3]
        rows = []
        cases = people_to_place(people_dir)[:limit]
        for n, (image, person) in enumerate(cases):
            photo = cv2.imread(str(image.path))
            if photo is None:
                raise OSError(f"{image.path}: cannot read the photograph")
            for name, (shoulder_centre, yaw_deg) in placements.items():
                board = bodies.billboard(photo, person.box, person.joints, shoulder_centre, kinect, yaw_deg)
                colour, depth_m = bodies.render_kinect_view([board], noise_seed=n)
                photo_shoulders_px = np.linalg.norm(np.subtract(person.joints["left_shoulder"],
                                                                person.joints["right_shoulder"]))
                rows.append(_score_view(estimator, colour, depth_m, board, K, world_from_sensor,
                                        f"{image.dataset}/{image.path.name}", name,
                                        person.head_size / max(photo_shoulders_px, 1e-6)))
        return rows
    finally:
        rig.set_scale(1)


def _table_plane_in_camera(world_from_sensor) -> np.ndarray:
    """The table top (world y = TABLE_Y, normal up) as n . p + d = 0 in the camera frame."""
    R, c = world_from_sensor[:3, :3], world_from_sensor[:3, 3]
    n = scenario.UP
    return np.append(R.T @ n, n.dot(c) - scenario.TABLE_Y)


def _visible(depth_m, truth_px_z) -> bool:
    """The joint's pixel is in the view and nothing nearer (the table) covers it."""
    (u, v), z = truth_px_z
    ui, vi = int(round(u)), int(round(v))
    h, w = depth_m.shape
    return 0 <= ui < w and 0 <= vi < h and depth_m[vi, ui] > z - 0.03


def _score_view(estimator, colour, depth_m, board, K, world_from_sensor, image_name, placement,
                head_per_shoulder_width) -> dict:
    """Detects, matches, lifts (with the table plane, as the runner's body_pose module) and scores
    one rendered view. A joint's 2-D keypoint is right when within half the head segment (PCKh@0.5,
    the segment scaled from the photo by the shoulders' width)."""
    from . import body
    joint_names = list(board.joints_in_world)
    uv, z = render.project(np.array([board.joints_in_world[k] for k in joint_names]), world_from_sensor, K)
    truth_px = {k: (uv[i], z[i]) for i, k in enumerate(joint_names)}  # joint -> (pixel, depth)
    centre_px = 0.5 * (truth_px["left_shoulder"][0] + truth_px["right_shoulder"][0])
    width_px = np.linalg.norm(truth_px["left_shoulder"][0] - truth_px["right_shoulder"][0])
    head_px = head_per_shoulder_width * width_px
    row = {"image": image_name, "placement": placement, "detected": False, "errors_cm": {}, "right_2d": {},
           "hidden": [], "truth_lifted_errors_cm": {}}
    table_plane = _table_plane_in_camera(world_from_sensor)
    # The lifting and the frames alone: the true keypoints lifted with the rendered depth.
    names = [j for j in ARM_JOINTS if j in board.joints_in_world]
    true_kp = np.array([[*truth_px[j][0], 1.0] for j in names])
    for j, p in zip(names, body.lift_keypoints(true_kp, depth_m, K, depth_offset_m=[0.0] * len(names),
                                               table_plane=table_plane, background_margin_m=0.0)):
        if _visible(depth_m, truth_px[j]) and np.all(np.isfinite(p[:3])):
            in_world = world_from_sensor[:3, :3] @ p[:3] + world_from_sensor[:3, 3]
            row["truth_lifted_errors_cm"][j] = 100.0 * float(np.linalg.norm(in_world - board.joints_in_world[j]))
    best, best_d = None, np.inf
    for person in estimator.detect(colour):
        idx = {n: i for i, n in enumerate(person.names)}
        kp = np.asarray(person.keypoints)
        d = np.linalg.norm(0.5 * (kp[idx["left_shoulder"], :2] + kp[idx["right_shoulder"], :2]) - centre_px)
        if d < best_d:
            best, best_d = person, d
    if best is None or best_d > max(width_px, 20.0):
        return row
    row["detected"] = True
    kp = np.asarray(best.keypoints)
    lifted = body.lift_keypoints(kp, depth_m, K, depth_offset_m=[0.0] * len(kp), table_plane=table_plane)
    idx = {n: i for i, n in enumerate(best.names)}
    for joint in names:
        (u, v), z = truth_px[joint]
        if not _visible(depth_m, truth_px[joint]):
            row["hidden"].append(joint)  # outside the view, or the table in front of it
            continue
        row["right_2d"][joint] = bool(np.linalg.norm(kp[idx[joint], :2] - (u, v)) <= 0.5 * head_px)
        p = lifted[idx[joint], :3]
        if not np.all(np.isfinite(p)):
            row["errors_cm"][joint] = float("nan")
            continue
        in_world = world_from_sensor[:3, :3] @ p + world_from_sensor[:3, 3]
        row["errors_cm"][joint] = 100.0 * float(np.linalg.norm(in_world - board.joints_in_world[joint]))
    return row


def summary(rows: List[dict]) -> Dict[str, dict]:
    """Per placement and over all: people placed, detected share, arm joints scored, median error
    (cm; a joint lifted to NaN counts as infinitely wrong), share within 5 and 10 cm."""
    out = {}
    groups = {name: [r for r in rows if r["placement"] == name] for name in dict.fromkeys(r["placement"] for r in rows)}
    groups["all"] = rows
    for name, group in groups.items():
        pairs = [(e, r["right_2d"][j]) for r in group if r["detected"] for j, e in r["errors_cm"].items()]
        errors = np.array([e for e, _ in pairs], float)
        errors = np.where(np.isfinite(errors), errors, np.inf)
        right = np.array([ok for _, ok in pairs], bool)
        lifted_right = errors[right]
        out[name] = {
            "people": len(group), "detected_fraction": float(np.mean([r["detected"] for r in group])) if group else None,
            "joints": int(errors.size),
            "right_2d_fraction": float(np.mean(right)) if right.size else None,
            "error_cm_median": float(np.median(errors)) if errors.size else None,
            "within_5cm": float(np.mean(errors <= 5)) if errors.size else None,
            "within_10cm": float(np.mean(errors <= 10)) if errors.size else None,
            # The lifting and the frames alone: joints whose 2-D keypoint was right.
            "right_2d_error_cm_median": float(np.median(lifted_right)) if lifted_right.size else None,
            "right_2d_within_5cm": float(np.mean(lifted_right <= 5)) if lifted_right.size else None,
            "joints_hidden": int(sum(len(r["hidden"]) for r in group)),
            "truth_lifted_error_cm_median": _median([e for r in group for e in r["truth_lifted_errors_cm"].values()]),
        }
    return out


def _median(values):
    return float(np.median(values)) if len(values) else None


def format_table(stats: Dict[str, dict]) -> str:
    lines = ["| placement | people | detected | arm joints seen | 2-D right (PCKh@0.5) | median 3-D error | "
             "within 5 cm | within 10 cm | 2-D right: median 3-D error | true keypoints lifted: median error |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, s in stats.items():
        def f(v, scale=100, unit=" %"):
            return "—" if v is None else ("∞" if not np.isfinite(v) else f"{scale * v:.1f}{unit}")
        lines.append(f"| {name} | {s['people']} | {f(s['detected_fraction'])} | {s['joints']} | "
                     f"{f(s['right_2d_fraction'])} | {f(s['error_cm_median'], 1, ' cm')} | {f(s['within_5cm'])} | "
                     f"{f(s['within_10cm'])} | {f(s['right_2d_error_cm_median'], 1, ' cm')} | "
                     f"{f(s['truth_lifted_error_cm_median'], 1, ' cm')} |")
    return "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rigsense.eval_sim_bodies", description=__doc__.split("\n\n")[0])
    parser.add_argument("people_dir", nargs="?", default=str(Path(__file__).resolve().parents[2].parent / "shared/data/people"),
                        help="../shared/data/people (default: beside the checkout)")
    parser.add_argument("--variant", default="full", choices=["lite", "full", "heavy"])
    parser.add_argument("--tiles", action="store_true", help="the person detector on tiles too (detector_tiles)")
    parser.add_argument("--passes", type=int, default=1, help="detection passes (detection_passes; default 1)")
    parser.add_argument("--json", action="store_true", help="print the rows and the summary as JSON")
    args = parser.parse_args(argv)
    if not (Path(args.people_dir) / "README.txt").exists():
        print(f"eval_sim_bodies: {args.people_dir}: not the people data set (../shared/data/people)", file=sys.stderr)
        return 2
    rows = evaluate(Path(args.people_dir), variant=args.variant, detector_tiles=args.tiles,
                    detection_passes=args.passes)
    stats = summary(rows)
    if args.json:
        print(json.dumps({"summary": stats, "rows": rows}, indent=1))
    else:
        print(format_table(stats))
    return 0


if __name__ == "__main__":
    sys.exit(main())
