"""rigsense.face.NeuralFaceDetector (BlazeFace by OpenCV dnn) through the bindings: its contract,
its faces on unseen FG-NET subjects against the true pupils, and rigsense-extract's
`--photo-detector neural` chain equal to the same chain through the bindings (the network's box in
alt2's frame, SDM landmarks), photograph by photograph. The C++ side (anchors, tiles, errors) is
tests/cpp/face/test_neural_face_detector.cpp."""
import csv
import pickle
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, app_path, data_path

MODELS = ROOT / "models" / "face_detection"


@pytest.fixture(scope="module")
def face():
    from rigsense import face as module
    if not (MODELS / "face_detection_short_range.onnx").exists():
        import os
        if not os.environ.get("RIGSENSE_FACE_DETECTION_MODEL_DIR"):
            pytest.skip(f"face detection models not fetched: {MODELS} (run scripts/fetch-pose-model)")
    return module


def fgnet_rows(step):
    fgnet = data_path("landmarks/fgnet")
    with open(fgnet / "eyes.csv") as f:
        return fgnet, [r for r in csv.DictReader(f) if int(r["image"][:3]) >= 51][::step]


def holds(box, x, y):
    bx, by, bw, bh = box
    return bx <= x <= bx + bw and by <= y <= by + bh


def test_contract_on_unseen_fgnet_photographs(face):
    import cv2

    fgnet, rows = fgnet_rows(6)
    detector = face.NeuralFaceDetector.default()
    assert detector.options.model == "short_range"
    assert face.NEURAL_FACE_KEYPOINTS[:2] == ("right_eye", "left_eye")
    right = 0
    for row in rows:
        bgr = cv2.imread(str(fgnet / "images" / row["image"]), cv2.IMREAD_COLOR)
        faces = detector.detect(bgr)
        assert isinstance(faces, list)
        if not faces:
            continue
        f = faces[0]
        assert len(f.box) == 4 and len(f.cascade_box) == 4
        assert all(isinstance(v, int) for v in f.cascade_box)
        assert 0.5 <= f.confidence <= 1.0
        assert f.keypoints.shape == (6, 2)
        pupils = [(float(row["pupilA_x"]), float(row["pupilA_y"])), (float(row["pupilB_x"]), float(row["pupilB_y"]))]
        if all(holds(f.box, *p) for p in pupils):
            right += 1
            iod = np.hypot(pupils[1][0] - pupils[0][0], pupils[1][1] - pupils[0][1])
            # the person's right eye is eye A (the image's left) in these frontal photographs
            assert np.hypot(*(f.keypoints[0] - pupils[0])) < 0.35 * iod, row["image"]
            assert np.hypot(*(f.keypoints[1] - pupils[1])) < 0.35 * iod, row["image"]
    assert right >= len(rows) - 1, f"{right} of {len(rows)}"  # measured: all 29
    assert "NeuralFaceDetection(box=" in repr(f)


def test_options_are_checked_and_named(face):
    options = face.NeuralFaceDetectorOptions()
    with pytest.raises(ValueError, match="model"):
        options.model = "long_range"
    options.score_threshold = 2.0
    with pytest.raises(ValueError, match="score_threshold"):
        face.NeuralFaceDetector(options)
    missing = face.NeuralFaceDetectorOptions()
    missing.model_dir = "/nonexistent/models"
    with pytest.raises(OSError, match="fetch-pose-model"):
        face.NeuralFaceDetector(missing)
    with pytest.raises(ValueError, match="image"):
        face.NeuralFaceDetector.default().detect(np.zeros((0, 0, 3), np.uint8))
    assert face.NeuralFaceDetector.default().detect(np.full((240, 320, 3), 127, np.uint8)) == []


def test_extract_with_the_neural_detector_is_the_same_chain_through_the_bindings(face, tmp_path):
    import cv2

    app_path("rigsense-extract")
    fgnet, rows = fgnet_rows(12)
    photos = tmp_path / "fgnet"
    photos.mkdir()
    for row in rows:
        (photos / row["image"]).symlink_to(fgnet / "images" / row["image"])
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "rigsense.extract", str(photos), "--out", str(out), "--quiet",
                           "--photo-detector", "neural"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    with open(out / "fgnet.csv") as f:
        by_image = {r["source"]: r for r in csv.DictReader(f)}
    detector = face.NeuralFaceDetector.default()
    landmarks = face.LandmarkDetector.default()
    for row in rows:
        gray = cv2.imread(str(fgnet / "images" / row["image"]), cv2.IMREAD_GRAYSCALE)  # as the command reads
        faces = detector.detect(gray)
        assert faces, row["image"]
        points = np.asarray(landmarks.fit(gray, faces[0].cascade_box))
        got = by_image[row["image"]]
        assert got["success"] == "1", row["image"]
        xy = np.array([[float(got[f"x_{i}"]), float(got[f"y_{i}"])] for i in range(68)])
        np.testing.assert_allclose(xy, points, atol=1e-4, err_msg=row["image"])
        assert float(got["confidence"]) == pytest.approx(faces[0].confidence, abs=1e-6)


def test_results_pickle(face):
    import cv2

    fgnet, rows = fgnet_rows(40)
    f = face.NeuralFaceDetector.default().detect(cv2.imread(str(fgnet / "images" / rows[0]["image"])))[0]
    g = pickle.loads(pickle.dumps(f))
    assert g.box == f.box and g.confidence == f.confidence and g.cascade_box == f.cascade_box
    np.testing.assert_array_equal(g.keypoints, f.keypoints)
