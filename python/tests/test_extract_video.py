"""rigsense-extract on a video made from the simulator's camera frames (python -m rigsense.sim, a 2 s
session at 5 frames/s): a row for every frame, the face found and its id stable; the same session
read as a session folder gives one output per colour stream; JSON lines, --columns and --annotate."""
import csv
import json
import subprocess
import sys

import pytest
from conftest import app_path

FPS = 5


@pytest.fixture(autouse=True)
def built_command():
    """Skips (naming it) when rigsense-extract is not built; python -m rigsense.extract runs it."""
    return app_path("rigsense-extract")


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sim") / "session"
    done = subprocess.run([sys.executable, "-m", "rigsense.sim", "--out", str(folder), "--seconds", "2",
                           "--fps", str(FPS), "--seed", "1"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return folder


@pytest.fixture(scope="module")
def video(session):
    import cv2

    with open(session / "camera0" / "colour.csv") as f:
        files = [session / "camera0" / row["file"] for row in csv.DictReader(f)]
    first = cv2.imread(str(files[0]))
    path = session.parent / "camera0.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), FPS, (first.shape[1], first.shape[0]))
    for file in files:
        writer.write(cv2.imread(str(file)))
    writer.release()
    return path, len(files)


def extract(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "rigsense.extract", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_video_gives_a_row_per_frame_and_a_stable_face_id(video, tmp_path):
    path, n_frames = video
    done = extract(path, "--out", tmp_path, "--annotate")
    assert done.returncode == 0, done.stderr
    rows = read_csv(tmp_path / "camera0.csv")
    assert [int(r["frame"]) for r in rows] == list(range(n_frames))
    found = [r for r in rows if r["success"] == "1"]
    assert len(found) == n_frames, [(r["frame"], r["stage"]) for r in rows]
    assert {r["face_id"] for r in found} == {"0"}
    assert all(r["pose_success"] == "1" for r in found)
    assert sum(r["gaze_success"] == "1" for r in found) >= n_frames - 1
    # the face is in the box, the landmarks in the face
    for r in found:
        x, y, w, h = (int(r[k]) for k in ("box_x", "box_y", "box_w", "box_h"))
        assert x <= float(r["x_30"]) <= x + w and y <= float(r["y_30"]) <= y + h
    # the annotated video holds every frame
    import cv2

    annotated = [p for p in tmp_path.iterdir() if p.name.startswith("camera0_annotated")]
    assert len(annotated) == 1, list(tmp_path.iterdir())
    capture = cv2.VideoCapture(str(annotated[0]))
    count = 0
    while capture.read()[0]:
        count += 1
    assert count == n_frames


def test_session_folder_gives_one_output_per_colour_stream(session, tmp_path):
    done = extract(session, "--out", tmp_path, "--quiet", "--columns", "frame,timestamp_s,face_id,success")
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    outputs = sorted(p.name for p in tmp_path.glob("*.csv"))
    manifest = json.loads((session / "session.json").read_text())
    colour = sorted(f"{s['sensor']}.csv" for s in manifest["streams"] if s["kind"] == "colour")
    assert "camera0.csv" in colour and outputs == colour  # the cameras and the Kinects' colour
    rows = read_csv(tmp_path / "camera0.csv")
    assert list(rows[0]) == ["frame", "timestamp_s", "face_id", "success"]
    with open(session / "camera0" / "colour.csv") as f:
        stamps = [float(r["timestamp_s"]) for r in csv.DictReader(f)]
    assert [float(r["timestamp_s"]) for r in rows] == pytest.approx(stamps)


def test_jsonl_and_prefix_columns(video, tmp_path):
    path, n_frames = video
    done = extract(path, "--out", tmp_path, "--quiet", "--format", "jsonl", "--columns", "frame,eye_left_*",
                   "--max-frames", 3)
    assert done.returncode == 0, done.stderr
    lines = (tmp_path / "camera0.jsonl").read_text().splitlines()
    assert len(lines) == 3
    first = json.loads(lines[0])
    assert list(first)[0] == "frame" and all(k == "frame" or k.startswith("eye_left_") for k in first)
    assert "eye_left_x" in first
