"""rigsense-extract on bad input: an unreadable input exits 2 with a message naming it; a broken
image inside a folder is a row with success 0 and the run goes on; a video cut short keeps the
rows of the frames it has and says it ended early; a bad argument exits 2."""
import csv
import subprocess
import sys

import numpy as np
import pytest
from conftest import app_path


@pytest.fixture(autouse=True)
def built_command():
    """Skips (naming it) when rigsense-extract is not built; python -m rigsense.extract runs it."""
    return app_path("rigsense-extract")


def extract(*args):
    return subprocess.run([sys.executable, "-m", "rigsense.extract", *map(str, args)], capture_output=True,
                          text=True, timeout=60)


def test_missing_input_exits_2_naming_it(tmp_path):
    missing = tmp_path / "no_such_video.mp4"
    done = extract(missing, "--out", tmp_path / "out")
    assert done.returncode == 2
    assert str(missing) in done.stderr and "no such file" in done.stderr


def test_unreadable_video_exits_2_naming_it(tmp_path):
    garbage = tmp_path / "garbage.mp4"
    garbage.write_bytes(np.random.default_rng(0).integers(0, 256, 5000, dtype=np.uint8).tobytes())
    done = extract(garbage, "--out", tmp_path / "out")
    assert done.returncode == 2, done.stderr
    assert str(garbage) in done.stderr and "cannot open" in done.stderr


def test_folder_without_images_exits_2(tmp_path):
    (tmp_path / "empty").mkdir()
    done = extract(tmp_path / "empty", "--out", tmp_path / "out")
    assert done.returncode == 2
    assert str(tmp_path / "empty") in done.stderr and "no image files" in done.stderr


def test_a_broken_image_is_a_row_with_success_0(tmp_path):
    import cv2

    photos = tmp_path / "photos"
    photos.mkdir()
    cv2.imwrite(str(photos / "a.png"), np.full((120, 160, 3), 128, np.uint8))
    (photos / "b.jpg").write_bytes(b"\xff\xd8\xff\xe0 not really a jpeg")
    cv2.imwrite(str(photos / "c.png"), np.full((120, 160, 3), 90, np.uint8))
    done = extract(photos, "--out", tmp_path / "out", "--quiet")
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "out" / "photos.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["frame"], r["source"], r["success"], r["face_id"]) for r in rows] == [
        ("0", "a.png", "0", "-1"), ("1", "b.jpg", "0", "-1"), ("2", "c.png", "0", "-1")]
    assert rows[1]["x_0"] == "nan"


def test_bad_arguments_exit_2(tmp_path):
    (tmp_path / "p").mkdir()
    import cv2

    cv2.imwrite(str(tmp_path / "p" / "a.png"), np.zeros((50, 50), np.uint8))
    done = extract(tmp_path / "p", "--out", tmp_path / "out", "--columns", "frame,no_such_column")
    assert done.returncode == 2 and "no_such_column" in done.stderr
    done = extract(tmp_path / "p", "--out", tmp_path / "out", "--format", "xml")
    assert done.returncode == 2 and "--format" in done.stderr
    done = extract(tmp_path / "p")
    assert done.returncode == 2 and "--out" in done.stderr


def test_a_video_that_ends_early_keeps_its_rows_and_says_so(tmp_path):
    import cv2

    whole = tmp_path / "whole.avi"
    writer = cv2.VideoWriter(str(whole), cv2.VideoWriter_fourcc(*"MJPG"), 10, (160, 120))
    rng = np.random.default_rng(1)
    for _ in range(10):
        writer.write(cv2.GaussianBlur(rng.integers(0, 256, (120, 160, 3), dtype=np.uint8), (0, 0), 3))
    writer.release()
    cut = tmp_path / "cut.avi"
    data = whole.read_bytes()
    cut.write_bytes(data[:len(data) // 2])  # the header still announces 10 frames
    done = extract(cut, "--out", tmp_path / "out")
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "out" / "cut.csv") as f:
        rows = list(csv.DictReader(f))
    assert 0 < len(rows) < 10
    assert [int(r["frame"]) for r in rows] == list(range(len(rows)))
    assert f"{cut}: the video ended early: {len(rows)} of 10 frames" in done.stderr
