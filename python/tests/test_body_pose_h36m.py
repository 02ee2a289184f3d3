"""End to end on Human3.6M (../shared/data/people/h36m): 2-D keypoints from the real photograph,
lifted with a depth image rendered from the annotated 3-D joints (camera frame, metres) by the
annotated camera: capsules along the bones (radii about the limbs': upper arm 4.5 cm, forearm
3.5 cm, hands 2.5 cm, torso 12 cm, thighs 7 cm, shins 5 cm), a head sphere of 10 cm, a far wall at
10 m; z-buffered surface points every 3 mm. The lifted arm joints against the annotated 3-D joints
(measured 2026-12-23: median 5.0 cm over the 24 shoulders, elbows and wrists of the 4 images, 71 %
within 10 cm; the misses are self-occluded joints, whose keypoint lands on the torso or the other
arm in front: the visible ones have a median 4.6 cm, 84 % within 10 cm; docs/body-pose.md)."""
import pickle

import cv2
import numpy as np
import pytest

from conftest import data_path

import rigsense.body as body

BONES = [(8, 11, .06), (11, 12, .045), (12, 13, .035), (8, 14, .06), (14, 15, .045), (15, 16, .035), (0, 8, .12),
         (8, 9, .05), (0, 1, .08), (1, 2, .07), (2, 3, .05), (0, 4, .08), (4, 5, .07), (5, 6, .05)]
ARMS = {"left_shoulder": 11, "left_elbow": 12, "left_wrist": 13, "right_shoulder": 14, "right_elbow": 15,
        "right_wrist": 16}


def render(S, K, h, w, far=10.0):
    points = []

    def capsule(a, b, r):
        axis = b - a
        length = np.linalg.norm(axis)
        u = axis / length
        t = np.cross(u, [0, 0, 1.0])
        t /= np.linalg.norm(t)
        v = np.cross(u, t)
        s, ang = np.meshgrid(np.arange(-r, length + r, 0.003), np.arange(0, 2 * np.pi, np.pi / 90))
        along = np.clip(s, 0, length)
        radius = np.sqrt(np.maximum(r * r - (s - along) ** 2, 0))
        p = a + s[..., None] * u + radius[..., None] * (np.cos(ang)[..., None] * t + np.sin(ang)[..., None] * v)
        points.append(p.reshape(-1, 3))

    for i, j, r in BONES:
        capsule(S[i], S[j], r)
    for wrist, elbow in [(13, 12), (16, 15)]:
        u = (S[wrist] - S[elbow]) / np.linalg.norm(S[wrist] - S[elbow])
        capsule(S[wrist], S[wrist] + 0.08 * u, 0.025)
    sphere = np.random.default_rng(0).normal(size=(40000, 3))
    points.append(S[10] + 0.1 * sphere / np.linalg.norm(sphere, axis=1)[:, None])
    P = np.concatenate(points)
    uvw = (K @ P.T).T
    u = np.round(uvw[:, 0] / uvw[:, 2]).astype(int)
    v = np.round(uvw[:, 1] / uvw[:, 2]).astype(int)
    ok = (u >= 0) & (u < w) & (v >= 0) & (v < h)
    depth = np.full((h, w), np.inf, np.float32)
    np.minimum.at(depth, (v[ok], u[ok]), P[ok, 2].astype(np.float32))
    depth = cv2.erode(depth, np.ones((3, 3), np.uint8))  # the splatting's pinholes
    depth[~np.isfinite(depth)] = far
    return depth


def human36m_samples():
    """(image name, K, S (17, 3) camera-frame joints in metres, BGR photograph) of each Human3.6M
    photograph of ../shared/data/people/h36m, by its annotated camera."""
    folder = data_path("people/h36m")
    d = np.load(folder / "test_h36m_body3d.npz")
    cameras = pickle.load(open(folder / "cameras.pkl", "rb"))
    for n, image in enumerate(d["imgname"]):
        subject, camera = image.split("/")[0], image.split(".")[1].split("/")[0]
        c = cameras[(subject, camera)]
        K = np.array([[c["f"][0, 0], 0, c["c"][0, 0]], [0, c["f"][1, 0], c["c"][1, 0]], [0, 0, 1]])
        yield image, K, d["S"][n, :, :3], cv2.imread(str(folder / image))


def test_lifted_arm_joints_against_human36m_3d():
    samples = list(human36m_samples())
    try:
        estimator = body.PoseEstimator.default()
    except OSError as e:
        pytest.skip(f"pose models not fetched (run scripts/fetch-pose-model): {e}")
    names = body.pose_keypoint_names()
    errors = []
    for image, K, S, bgr in samples:
        people = estimator.detect(bgr)
        assert len(people) >= 1, image
        joints = body.lift_keypoints(people[0].keypoints, render(S, K, *bgr.shape[:2]), K)
        errors += [np.linalg.norm(joints[names.index(name), :3] - S[i]) for name, i in ARMS.items()]
    errors = np.array(errors)
    assert len(errors) == 24 and np.isfinite(errors).all()
    assert np.median(errors) < 0.06, np.round(errors, 3)
    assert np.mean(errors < 0.10) >= 0.65, np.round(errors, 3)
