"""rigsense.face.FaceTracker: a real FG-NET photo drifting 2 px per frame in a 640x480 frame;
tracking frames keep the detection frames' landmark error, a blank frame loses the face and the
next frame detects again; bad input. (The C++ test, tests/cpp/face/test_face_tracker.cpp, also
rotates the photo and covers more subjects.)"""
import numpy as np
import pytest
from PIL import Image

import rigsense.face as face
from conftest import data_path


def _read_pts(path):
    values = path.read_text().split("{")[1].split("}")[0].split()
    return np.array(values, dtype=float).reshape(-1, 2)


def _nme(shape, truth):
    iod = np.linalg.norm(truth[31] - truth[36])
    return float(np.mean(np.linalg.norm(shape - truth, axis=1)) / iod)


def _video(count):
    images, points = data_path("landmarks/fgnet/images"), data_path("landmarks/fgnet/points")
    photo = Image.open(images / "060A05.jpg").convert("L")
    scale = 0.8 * 480 / photo.height
    small = np.array(photo.resize((round(photo.width * scale), round(photo.height * scale)), Image.BOX))
    canvas = np.full((480, 640), 110, np.uint8)
    y0, x0 = (480 - small.shape[0]) // 2, (640 - small.shape[1]) // 2
    canvas[y0 : y0 + small.shape[0], x0 : x0 + small.shape[1]] = small
    truth = _read_pts(points / "060A05.pts") * np.array([small.shape[1] / photo.width, small.shape[0] / photo.height])
    truth += (x0, y0)
    # np.roll wraps only the uniform background around: a pure 2 px / 1 px shift per frame.
    return [(np.ascontiguousarray(np.roll(canvas, (k, 2 * k), axis=(0, 1))), truth + (2 * k, k)) for k in range(count)]


def test_tracking_keeps_the_detection_error_and_recovers_after_a_blank_frame():
    tracker = face.FaceTracker()
    detection, tracking = [], []
    for k, (frame, truth) in enumerate(_video(12)):
        r = tracker.update(frame)
        assert r.stage == ("detection" if k in (0, 10) else "tracking"), (k, r)
        assert r.landmarks.shape == (68, 2) and len(r.box) == 4 and r.time_ms > 0
        (detection if r.stage == "detection" else tracking).append(_nme(r.landmarks, truth))
        if r.stage == "tracking":
            assert r.confidence >= 0.5
    # C++ test bound: tracking frames within 0.01 NME of the detection frames.
    assert np.mean(tracking) < np.mean(detection) + 0.01, (detection, tracking)

    blank = tracker.update(np.full((480, 640), 110, np.uint8))
    assert blank.stage == "lost" and blank.landmarks is None and blank.box is None
    assert 0 <= blank.tracking_confidence < 0.5 and blank.confidence == 0
    frame, _ = _video(1)[0]
    assert tracker.update(np.ascontiguousarray(np.stack([frame] * 3, axis=2))).stage == "detection"  # BGR
    assert tracker.update(frame).stage == "tracking"
    tracker.reset()
    assert tracker.update(frame).stage == "detection"


def test_options_and_bad_input():
    options = face.FaceTrackerOptions()
    assert options.detect_every == 10 and options.min_confidence == 0.5
    assert options.detector.max_detection_width_px == 640
    options.detect_every = 3
    options.detector.min_neighbors = 4
    assert options.detector.min_neighbors == 4  # the nested options are writable in place
    tracker = face.FaceTracker(options)
    with pytest.raises(ValueError, match="image"):
        tracker.update(np.zeros((0, 0), np.uint8))
    with pytest.raises(ValueError, match="image"):
        tracker.update(np.zeros((480, 640), np.float32))
    options.detect_every = 0
    with pytest.raises(ValueError, match="detect_every"):
        face.FaceTracker(options)
    assert face.FaceTracker().update(np.zeros((480, 640), np.uint8)).stage == "lost"
