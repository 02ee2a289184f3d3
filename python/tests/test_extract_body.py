"""rigsense-extract --body on real photographs (../shared/data/people: COCO and MPII) and on a video
made from one: <name>.bodies.csv holds, per frame and person, BlazePose's 33 keypoints. The oracle:
rigsense.body.PoseEstimator.detect on the same image (photographs), the same people and keypoints.
A video keeps a person's id; --columns and JSON lines select body columns too; --annotate draws the
skeletons; without the pose models the command exits 2 saying to run scripts/fetch-pose-model."""
import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import app_path, data_path

import rigsense.body as body


@pytest.fixture(autouse=True)
def built_command():
    """Skips (naming it) when rigsense-extract is not built; python -m rigsense.extract runs it."""
    return app_path("rigsense-extract")


def extract(*args, timeout=180, env=None):
    return subprocess.run([sys.executable, "-m", "rigsense.extract", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, env=env)


def estimator():
    """The command's estimator: the defaults, two detection passes (src/apps/extract/bodies.cpp)."""
    options = body.PoseEstimatorOptions()
    options.detection_passes = 2
    try:
        return body.PoseEstimator(options)
    except OSError as e:  # rigsense.FileError
        pytest.skip(f"pose models not fetched (run scripts/fetch-pose-model): {e}")


@pytest.fixture(scope="module")
def photos(tmp_path_factory):
    folder = tmp_path_factory.mktemp("people") / "people"
    folder.mkdir()
    for sub in ("coco", "mpii"):
        for path in sorted(data_path(f"people/{sub}").glob("*.jpg")):
            (folder / path.name).symlink_to(path)
    return folder


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_the_body_file_holds_the_estimators_own_keypoints(photos, tmp_path):
    import cv2

    e = estimator()
    names = body.pose_keypoint_names()
    done = extract(photos, "--out", tmp_path, "--body")
    assert done.returncode == 0, done.stderr
    rows = read_rows(tmp_path / "people.bodies.csv")
    header = list(rows[0])
    assert header[:11] == ["frame", "timestamp_s", "source", "person_id", "score", "detection_score", "box_x",
                           "box_y", "box_w", "box_h", "time_ms"]
    assert header[11:] == [f"{n}_{c}" for n in names for c in ("x", "y", "confidence")]
    files = sorted(p.name for p in photos.iterdir())
    assert sorted({r["source"] for r in rows}) == files  # every photograph has rows
    with_people = 0
    for frame, name in enumerate(files):
        mine = [r for r in rows if r["source"] == name]
        assert all(int(r["frame"]) == frame for r in mine)
        people = e.detect(cv2.imread(str(photos / name)))
        if not people:
            assert [r["person_id"] for r in mine] == ["-1"], name
            continue
        with_people += 1
        assert [int(r["person_id"]) for r in mine] == list(range(len(people))), name
        for r, p in zip(mine, people):
            got = np.array([[float(r[f"{n}_{c}"]) for c in ("x", "y", "confidence")] for n in names])
            np.testing.assert_allclose(got[:, :2], p.keypoints[:, :2], atol=1e-4, err_msg=name)
            np.testing.assert_allclose(got[:, 2], p.keypoints[:, 2], atol=1e-6, err_msg=name)
            assert float(r["score"]) == pytest.approx(p.score, abs=1e-6)
            assert [float(r[k]) for k in ("box_x", "box_y", "box_w", "box_h")] == pytest.approx(p.box, abs=1e-4)
    # 8 of the 9 on 2026-12-24 (COCO 000000197388, a small person far off, is missed)
    assert with_people >= 7, f"people found in {with_people} of {len(files)} photographs"
    assert "with a person" in done.stderr


def test_columns_and_json_lines_select_body_columns(photos, tmp_path):
    estimator()
    done = extract(photos, "--out", tmp_path, "--quiet", "--body", "--format", "jsonl", "--max-frames", 2,
                   "--columns", "frame,source,person_id,nose_*,left_wrist_x")
    assert done.returncode == 0, done.stderr
    bodies = [json.loads(x) for x in (tmp_path / "people.bodies.jsonl").read_text().splitlines()]
    assert bodies and all(list(b) == ["frame", "source", "person_id", "nose_x", "nose_y", "nose_confidence",
                                      "left_wrist_x"] for b in bodies)
    assert all(isinstance(b["nose_x"], float) for b in bodies if b["person_id"] >= 0)
    faces = [json.loads(x) for x in (tmp_path / "people.jsonl").read_text().splitlines()]
    assert faces and all(list(f) == ["frame", "source"] for f in faces)  # the face table's share
    done = extract(photos, "--out", tmp_path, "--body", "--columns", "frame,no_such_joint_x")
    assert done.returncode == 2 and "no_such_joint_x" in done.stderr


def test_a_video_keeps_the_persons_id_and_annotate_draws_the_skeleton(tmp_path):
    import cv2

    estimator()
    photo = cv2.imread(str(data_path("people/coco/000000000785.jpg")))
    h, w = photo.shape[:2]
    video = tmp_path / "skier.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10, (w + 40, h))
    for k in range(10):  # the photograph moving 4 px a frame on a grey background
        frame = np.full((h, w + 40, 3), 110, np.uint8)
        frame[:, 4 * k:4 * k + w] = photo
        writer.write(frame)
    writer.release()
    done = extract(video, "--out", tmp_path, "--quiet", "--body", "--annotate")
    assert done.returncode == 0, done.stderr
    rows = read_rows(tmp_path / "skier.bodies.csv")
    assert [int(r["frame"]) for r in rows] == list(range(10))
    assert {r["person_id"] for r in rows} == {"0"}
    # the keypoints follow the person: the hips' centre moves about 4 px a frame
    hips = np.array([(float(r["left_hip_x"]) + float(r["right_hip_x"])) / 2 for r in rows])
    assert np.median(np.diff(hips)) == pytest.approx(4, abs=1.5)
    capture = cv2.VideoCapture(str(next(tmp_path.glob("skier_annotated.*"))))
    ok, drawn = capture.read()
    assert ok
    # the bone between the left shoulder and elbow, in draw_skeleton's bone colour (BGR 255, 128, 0)
    r = rows[0]
    a = np.array([float(r["left_shoulder_x"]), float(r["left_shoulder_y"])])
    b = np.array([float(r["left_elbow_x"]), float(r["left_elbow_y"])])
    assert float(r["left_shoulder_confidence"]) >= 0.5 and float(r["left_elbow_confidence"]) >= 0.5
    x, y = np.round((a + b) / 2).astype(int)
    patch = drawn[y - 1:y + 2, x - 1:x + 2].reshape(-1, 3).astype(int)
    assert np.min(np.abs(patch - [255, 128, 0]).sum(axis=1)) < 60, patch


def test_two_people_in_a_video_keep_their_own_ids(tmp_path):
    import cv2

    estimator()
    photo = cv2.imread(str(data_path("people/mpii/052475643.jpg")))  # two seated men, 854x480
    h, w = photo.shape[:2]
    video = tmp_path / "two.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10, (w + 60, h))
    for k in range(20):  # past a re-detection (PoseEstimator's every 15th frame)
        frame = np.full((h, w + 60, 3), 110, np.uint8)
        frame[:, 3 * k:3 * k + w] = photo
        writer.write(frame)
    writer.release()
    done = extract(video, "--out", tmp_path, "--quiet", "--body", "--columns", "frame,person_id,box_x,box_w")
    assert done.returncode == 0, done.stderr
    rows = read_rows(tmp_path / "two.bodies.csv")
    by_id = {}
    for r in rows:
        assert r["person_id"] != "-1", f"nobody in frame {r['frame']}"
        by_id.setdefault(r["person_id"], []).append(float(r["box_x"]) + float(r["box_w"]) / 2)
    frames_with_two = sum(1 for f in {r["frame"] for r in rows} if sum(r["frame"] == f for r in rows) == 2)
    assert frames_with_two >= 18, (frames_with_two, sorted(by_id))
    assert len(by_id) == 2, sorted(by_id)  # two ids over the 20 frames, none lost and renewed
    centres = sorted(by_id.values(), key=np.median)
    assert np.max(centres[0]) < np.min(centres[1])  # each id stays on its own man
    assert np.max(np.abs(np.diff(centres[0]) - 3)) < 10 and np.max(np.abs(np.diff(centres[1]) - 3)) < 10


def test_without_the_pose_models_it_says_to_fetch_them(photos, tmp_path):
    import os

    empty = tmp_path / "no_models"
    empty.mkdir()
    done = extract(photos, "--out", tmp_path / "out", "--body", env=dict(os.environ, RIGSENSE_POSE_MODEL_DIR=str(empty)))
    assert done.returncode == 2, done.stderr
    assert "--body" in done.stderr and "scripts/fetch-pose-model" in done.stderr
