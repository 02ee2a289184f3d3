"""rigsense.body's pose network and lifting through the Python contract of issue 26:
PoseEstimator.default().detect(bgr) -> people with .keypoints (K, 3) and .names; lift_keypoints
(keypoints_xyc, depth_m, K) -> (K, 4). The oracles: the annotations of ../shared/data/people
(PCKh@0.5, bounds a little under what scripts/eval-body-pose measured) and depth images rendered
in numpy from known 3-D joints."""
import os

import cv2
import numpy as np
import pytest

from conftest import data_path

import rigsense.body as body
from rigsense import eval_body_pose as ev


def estimator(**options):
    o = body.PoseEstimatorOptions()
    for k, v in options.items():
        setattr(o, k, v)
    try:
        return body.PoseEstimator(o)
    except OSError as e:  # rigsense.FileError
        pytest.skip(f"pose models not fetched (run scripts/fetch-pose-model): {e}")


def test_contract_detect_gives_named_keypoints_in_pixels():
    try:
        e = body.PoseEstimator.default()
    except OSError as err:
        pytest.skip(f"pose models not fetched (run scripts/fetch-pose-model): {err}")
    bgr = cv2.imread(str(data_path("people/coco/000000000785.jpg")))
    people = e.detect(bgr)
    assert len(people) == 1
    p = people[0]
    assert p.keypoints.shape == (33, 3) and p.keypoints.dtype == np.float64
    assert len(p.names) == 33 and p.names[0] == "nose" and p.names.index("left_shoulder") == 11
    for coco in ["nose", "left_eye", "right_eye", "left_ear", "right_ear", "left_shoulder", "right_shoulder",
                 "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip", "right_hip", "left_knee",
                 "right_knee", "left_ankle", "right_ankle"]:
        assert coco in p.names
    x, y, w, h = p.box
    assert 250 < x < 320 and 30 < y < 110 and w > 150 and h > 250  # the skier, annotated box (281, 45, 219, 347)
    assert 0.9 < p.score <= 1 and np.all((p.keypoints[:, 2] >= 0) & (p.keypoints[:, 2] <= 1))
    # a strided view (BGR -> RGB -> BGR) is copied, same answer
    again = e.detect(bgr[:, :, ::-1][:, :, ::-1])
    np.testing.assert_allclose(again[0].keypoints, p.keypoints, atol=1e-9)
    with pytest.raises(ValueError, match="^bgr"):
        e.detect(bgr.astype(np.float32))


def _pck(est):
    images = ev.load(data_path("people"))
    results = [ev.evaluate_image(im, est.detect(cv2.imread(str(im.path)))) for im in images]
    c, s = sum(r.correct for r in results), sum(r.scored for r in results)
    return c / s, sum(r.matched for r in results), sum(r.people for r in results)


def test_pckh_on_real_people_default():
    # measured 2026-12-23: 48.3 % (131/271), 22 of 41 people matched (one detector pass: BlazePose's
    # detector finds the main person of a crowded photograph only)
    pck, matched, people = _pck(estimator())
    assert people == 41
    assert pck >= 0.45 and matched >= 20


def test_pckh_on_real_people_tiles_and_passes():
    # measured 2026-12-23: 77.1 % (209/271), 37 of 41 matched (full network, tiles, 4 passes)
    pck, matched, people = _pck(estimator(detector_tiles=True, detection_passes=4))
    assert pck >= 0.74 and matched >= 35


K = np.array([[525.0, 0, 319.5], [0, 525.0, 239.5], [0, 0, 1]])


def render_spheres(spheres, far=4.0):
    """z-depth of the nearest of `spheres` [(centre, radius)] or the far plane, per pixel."""
    v, u = np.mgrid[0:480, 0:640].astype(float)
    rays = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], -1)
    t = np.full(u.shape, far)
    a = (rays ** 2).sum(-1)
    for c, r in spheres:
        b = -2 * rays @ np.asarray(c)
        disc = b * b - 4 * a * (np.dot(c, c) - r * r)
        hit = disc >= 0
        t[hit] = np.minimum(t[hit], ((-b - np.sqrt(np.where(hit, disc, 0))) / (2 * a))[hit])
    return t.astype(np.float32)


def test_lift_keypoints_recovers_rendered_joint_centres():
    offsets = body.pose_depth_offsets_m(33)
    rng = np.random.default_rng(7)
    names = body.pose_keypoint_names()
    joints = np.full((33, 3), np.nan)
    for name, p in {"left_shoulder": (0.18, -0.3, 2.2), "right_shoulder": (-0.18, -0.3, 2.2),
                    "left_elbow": (0.3, -0.05, 2.1), "right_elbow": (-0.3, -0.05, 2.15),
                    "left_wrist": (0.1, 0.0, 1.7), "right_wrist": (-0.4, 0.15, 2.0),
                    "left_hip": (0.12, 0.2, 2.25), "right_hip": (-0.12, 0.2, 2.25)}.items():
        joints[names.index(name)] = np.array(p) + rng.normal(0, 0.01, 3)
    drawn = ~np.isnan(joints[:, 0])
    depth = render_spheres([(joints[i], offsets[i]) for i in np.flatnonzero(drawn)])
    depth[:5] = np.nan  # rows without readings
    depth[5:10] = 0
    uv = (K @ np.where(drawn[:, None], joints, 1.0).T).T
    keypoints = np.column_stack([uv[:, 0] / uv[:, 2], uv[:, 1] / uv[:, 2], np.linspace(0.1, 0.9, 33)])
    keypoints[~drawn, :2] = [[600, 20]]  # on the far plane or the empty rows
    out = body.lift_keypoints(keypoints, depth, K)
    assert out.shape == (33, 4)
    np.testing.assert_allclose(out[:, 3], keypoints[:, 2])
    err = np.linalg.norm(out[drawn, :3] - joints[drawn], axis=1)
    assert err.max() < 0.006, err  # the window median lies a little behind the cap's apex
    assert np.isnan(out[~drawn, :3]).all()  # background (4 m, beyond the torso + 0.5 m) or no depth
    # a table top through the left wrist's surface point, n up: its samples go, so does the wrist
    wrist = names.index("left_wrist")
    surface = out[wrist, :3] * (1 - offsets[wrist] / np.linalg.norm(out[wrist, :3]))
    table = [0, -1, 0, surface[1] + 1.0]  # 1 m below the wrist (under everyone): nothing removed
    np.testing.assert_allclose(body.lift_keypoints(keypoints, depth, K, table_plane=table), out)
    table = [0, -1, 0, surface[1] - 0.2]  # 20 cm above it: the wrist is under the table top
    assert np.isnan(body.lift_keypoints(keypoints, depth, K, table_plane=table)[wrist, 2])
    with pytest.raises(ValueError, match="^depth_m"):
        body.lift_keypoints(keypoints, depth.astype(np.float64), K)
    with pytest.raises(ValueError, match="^keypoints_xyc"):
        body.lift_keypoints(keypoints[:, :2], depth, K)


def test_heatmap_refinement_when_the_model_has_the_heatmap(tmp_path):
    """A landmark ONNX converted with the heatmap output (Identity_3) is refined as MediaPipe does
    (7 x 7 weighted centroid); scripts/fetch-pose-model leaves the heatmap out (3 ms, no gain here)."""
    import shutil
    import subprocess
    import sys
    from conftest import ROOT
    models = ROOT / "models" / "pose"
    tflite = ROOT / ".models" / "node_modules" / "@mediapipe" / "pose" / "pose_landmark_lite.tflite"
    if not (models / "pose_detection.onnx").exists() or not tflite.exists():
        pytest.skip("pose models not fetched (run scripts/fetch-pose-model)")
    shutil.copy(models / "pose_detection.onnx", tmp_path)
    subprocess.run([sys.executable, str(ROOT / "scripts" / "pose_model" / "tflite_to_onnx.py"), str(tflite),
                    str(tmp_path / "pose_landmark_lite.onnx"), "--outputs", "Identity", "Identity_1", "Identity_3"],
                   check=True, capture_output=True)
    bgr = cv2.imread(str(data_path("people/coco/000000000785.jpg")))
    found = {}
    for refine in (False, True):
        found[refine] = estimator(model_dir=str(tmp_path), variant="lite", refine_from_heatmap=refine).detect(bgr)
    plain = estimator(variant="lite").detect(bgr)
    np.testing.assert_allclose(found[False][0].keypoints, plain[0].keypoints, atol=1e-4)
    moved = np.linalg.norm(found[True][0].keypoints[:, :2] - plain[0].keypoints[:, :2], axis=1)
    assert 0 < moved.max() < 15  # pixels: within about one heatmap cell of the ROI (442 / 64 = 7 px) x 2
    assert np.count_nonzero(moved > 1e-3) >= 5


def test_skeleton_from_pose_gives_the_upper_body_of_f4():
    names = body.pose_keypoint_names()
    joints = np.column_stack([np.arange(33) * 0.01, np.arange(33) * -0.02, 2 + np.arange(33) * 1e-3, np.full(33, 0.9)])
    joints[names.index("right_wrist"), 3] = 0.3
    joints[names.index("left_index"), :3] = np.nan
    s = body.skeleton_from_pose(joints, "upper_body")
    order = body.joint_names("upper_body")
    assert s["joints"].shape == (10, 3) and s["states"].dtype == np.uint8
    ls, rs = joints[names.index("left_shoulder"), :3], joints[names.index("right_shoulder"), :3]
    np.testing.assert_allclose(s["joints"][order.index("ShoulderCenter")], (ls + rs) / 2)
    le, re = joints[names.index("left_ear"), :3], joints[names.index("right_ear"), :3]
    np.testing.assert_allclose(s["joints"][order.index("Head")], (le + re) / 2)
    assert s["states"][order.index("WristRight")] == 1 and s["confidence"][order.index("WristRight")] == 0.3
    assert s["states"][order.index("WristLeft")] == 2
    assert np.isnan(s["joints"][order.index("HandLeft")]).all() and s["states"][order.index("HandLeft")] == 0
    with pytest.raises(ValueError, match="^joints"):
        body.skeleton_from_pose(joints[:, :3])
