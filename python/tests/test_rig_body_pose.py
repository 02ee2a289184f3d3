"""Skeletons from colour + depth in the runner (issue 26 part 2): the body_pose module on real
photographs of people. Each Human3.6M photograph (../shared/data/people/h36m) becomes a short
session of a Kinect whose colour is the photograph and whose depth is rendered from the annotated
3-D joints by the annotated camera (test_body_pose_h36m.render: capsules along the bones); the
runner replays it with modules body_pose + skeleton, and F4's arm joints are compared with the
annotated 3-D joints. Measured 2026-12-23: 21 of the 24 arm joints found, median 3.8 cm, 79 % of
the 24 within 10 cm (the kernels alone, detect() on each photograph: 24 found, median 5.0 cm,
test_body_pose_h36m)."""
import json

import numpy as np
import pytest

from conftest import run_runner
from rigsense import body, geometry, world
from test_body_pose_h36m import ARMS, human36m_samples, render

# F4's upper-body order: shoulder centre, head, left shoulder, elbow, wrist, hand, right ...
F4_INDEX = {"left_shoulder": 2, "left_elbow": 3, "left_wrist": 4, "right_shoulder": 6, "right_elbow": 7,
            "right_wrist": 8}


def kinect_rig(K, width, height):
    intrinsics = {"width": width, "height": height, "fx": K[0, 0], "fy": K[1, 1], "cx": K[0, 2], "cy": K[1, 2]}
    return {"version": 1, "world_frame": "kinect0", "sensors": [{
        "id": "kinect0", "kind": "kinect_v1", "intrinsics": intrinsics, "depth_scale": 1000.0,
        "world_from_sensor": {"R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 0]}}]}


def test_body_pose_module_gives_f4_arm_joints_of_real_photographs(tmp_path):
    samples = list(human36m_samples())
    try:
        body.PoseEstimator.default()
    except OSError as e:
        pytest.skip(f"pose models not fetched (run scripts/fetch-pose-model): {e}")
    errors = []
    for n, (image, K, S, bgr) in enumerate(samples):
        h, w = bgr.shape[:2]
        depth_mm = np.clip(np.round(render(S, K, h, w).astype(np.float64) * 1000), 0, 65535).astype(np.uint16)
        rig_path = tmp_path / f"rig{n}.json"
        rig_path.write_text(json.dumps(kinect_rig(K, w, h)))
        session = tmp_path / f"session{n}"
        with world.SessionWriter(str(session), geometry.load_rig(str(rig_path)), colour_format="png") as writer:
            for k in range(3):
                writer.add_colour("kinect0", k / 10, bgr)
                writer.add_depth("kinect0", k / 10, depth_mm)
        log = run_runner({"modules": ["body_pose", "skeleton"], "sources": [
            {"id": "*", "kind": "replay", "uri": str(session), "realtime": False}]}, tmp_path, f"run{n}")
        poses = [m for m in log if m["function"] == "getBodyPose" and m["state"] == 1]
        assert len(poses) == 3, image
        joints = np.array(poses[-1]["vector"], dtype=float).reshape(10, 3)
        errors += [np.linalg.norm(joints[F4_INDEX[name]] - S[i]) for name, i in ARMS.items()]
    errors = np.array(errors)
    found = np.isfinite(errors)
    # A joint the network barely sees (confidence under 0.1, skeleton_from_pose) is left out of F4:
    # measured 21 of the 24 found, median 3.8 cm, 79 % of all 24 within 10 cm.
    assert len(errors) == 24 and found.sum() >= 20, np.round(errors, 3)
    assert np.median(errors[found]) < 0.06, np.round(errors, 3)
    assert np.mean(np.where(found, errors, np.inf) < 0.10) >= 0.65, np.round(errors, 3)


def test_on_a_live_rig_the_network_runs_beside_the_sets(tmp_path):
    """A session replayed at recorded speed (25 Hz, as a live Kinect delivers) runs the network
    on a thread of its own (body_pose.background unset: every source at sensor speed): no set waits
    for it, so the first set has no body yet (its frame's bodies come with a later set), and the
    bodies that come are the network's: its n-th run on the photograph gives what the n-th set
    gives with the network in the set (background false; the estimator tracks from run to run,
    whichever frames it was given). 4 s of frames: the lane runs at nice +10, so on a machine busy
    with other work it may get its first frame only after a second or more."""
    try:
        body.PoseEstimator.default()
    except OSError as e:
        pytest.skip(f"pose models not fetched (run scripts/fetch-pose-model): {e}")
    image, K, S, bgr = next(iter(human36m_samples()))
    h, w = bgr.shape[:2]
    depth_mm = np.clip(np.round(render(S, K, h, w).astype(np.float64) * 1000), 0, 65535).astype(np.uint16)
    rig_path = tmp_path / "rig.json"
    rig_path.write_text(json.dumps(kinect_rig(K, w, h)))
    session = tmp_path / "session"
    frames = 100
    with world.SessionWriter(str(session), geometry.load_rig(str(rig_path)), colour_format="png") as writer:
        for k in range(frames):
            writer.add_colour("kinect0", k / 25, bgr)
            writer.add_depth("kinect0", k / 25, depth_mm)
    source = {"id": "*", "kind": "replay", "uri": str(session), "realtime": True}

    def poses(background):
        # stale_after_s longer than the session: on a loaded machine one run of the lane can take
        # longer than the default 0.5 s, and every body it gives would go out stale (state 0; a
        # fresh clone's scripts/test saw 3 runs and no valid body). What comes, not its age, is
        # what this test checks.
        config = {"modules": ["body_pose", "skeleton"], "sources": [source], "stale_after_s": 10.0}
        if background is not None:
            config["body_pose"] = {"background": background}
        name = f"background-{background}"
        log = run_runner(config, tmp_path, name)
        status = json.loads((tmp_path / name / "status.json").read_text())
        return [m for m in log if m["function"] == "getBodyPose"], status["modules"]["body_pose.kinect0"]

    beside, said = poses(None)
    inline, _ = poses(False)
    assert len(beside) == len(inline) == frames  # every set published, none waited for or dropped
    assert inline[0]["state"] == 1 and all(m["state"] == 1 for m in inline)
    assert beside[0]["state"] == 0, beside[0]  # its frame's bodies were not ready when it went out
    valid = [m for m in beside if m["state"] == 1]
    estimated = int(said.split("the network on ")[1].split(" frames")[0])  # runs delivered to a set
    assert 1 <= estimated < frames and len(valid) >= 1, said
    # The runs' results, in order, are the inline sets' results with the same run numbers: each
    # distinct body the sets published beside is the network's n-th result for an n after the
    # previous one's (which run a late set shows is not known from its position).
    arms = list(F4_INDEX.values())

    def arm_joints(message):
        return np.array(message["vector"], dtype=float).reshape(10, 3)[arms]

    def same(a, b):
        both = np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1)
        return both.sum() >= 4 and np.abs(a[both] - b[both]).max() < 1e-3

    results = []
    for m in valid:
        if not results or not np.array_equal(arm_joints(m), results[-1], equal_nan=True):
            results.append(arm_joints(m))
    assert 1 <= len(results) <= estimated, (len(results), said)
    run = 0
    for result in results:
        while run < estimated and not same(result, arm_joints(inline[run])):
            run += 1
        assert run < estimated, ("a result beside the sets is none of the network's runs in order", said, result)
        run += 1


def test_body_pose_background_must_be_a_boolean(tmp_path):
    from conftest import runner_path
    import subprocess

    config = tmp_path / "bad.json"
    config.write_text(json.dumps({"modules": ["body_pose"], "body_pose": {"background": "yes"},
                                  "sources": [{"id": "kinect0", "kind": "synthetic"}]}))
    done = subprocess.run([str(runner_path()), str(config)], capture_output=True, text=True, timeout=30)
    assert done.returncode == 2 and "body_pose.background" in done.stderr, done.stderr


def test_body_pose_must_come_before_skeleton(tmp_path):
    from conftest import runner_path
    import subprocess

    config = tmp_path / "bad.json"
    config.write_text(json.dumps({"modules": ["skeleton", "body_pose"],
                                  "sources": [{"id": "kinect0", "kind": "synthetic"}]}))
    done = subprocess.run([str(runner_path()), str(config)], capture_output=True, text=True, timeout=30)
    assert done.returncode == 2 and "body_pose must come before skeleton" in done.stderr
