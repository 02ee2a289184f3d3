"""rigsense.face.LandmarkDetector: the committed SDM model on FG-NET test subjects (051-066, never
seen in training) beats the mean shape in the same detected box; bad input; plugged-in landmarks.
The full evaluation (all 174 test images) is scripts/eval-landmarks, not this test."""
import numpy as np
import pytest
from PIL import Image

import rigsense.face as face
from conftest import data_path

PUPILS = (31, 36)


def _read_pts(path):
    values = path.read_text().split("{")[1].split("}")[0].split()
    return np.array(values, dtype=float).reshape(-1, 2)


def _nme(shape, truth):
    iod = np.linalg.norm(truth[PUPILS[0]] - truth[PUPILS[1]])
    return float(np.mean(np.linalg.norm(shape - truth, axis=1)) / iod)


def test_default_model_beats_the_mean_shape_on_test_subjects():
    images, points = data_path("landmarks/fgnet/images"), data_path("landmarks/fgnet/points")
    detector = face.LandmarkDetector.default()
    assert detector.num_stages >= 4
    fitted, baseline = [], []
    # Every 12th photo of subjects 051-066 (children and adults, grey scans and colour).
    names = sorted(p.stem for p in images.glob("*.jpg") if 51 <= int(p.stem[:3]) <= 66)[::12]
    for name in names:
        bgr = np.ascontiguousarray(np.array(Image.open(images / f"{name}.jpg").convert("RGB"))[:, :, ::-1])
        faces = face.detect_faces(bgr)
        if not faces:
            continue
        box = faces[0][:4]
        truth = _read_pts(points / f"{name}.pts")
        shape = detector.fit(bgr, box)
        assert shape.shape == (68, 2) and shape.dtype == np.float64
        fitted.append(_nme(shape, truth))
        baseline.append(_nme(detector.initial_shape(box), truth))
    assert len(fitted) >= 10
    # Measured on the whole test set (docs/face-frontend.md): median NME ~0.04, mean shape ~0.11.
    assert np.median(fitted) < 0.06, fitted
    assert np.median(fitted) < 0.6 * np.median(baseline), (fitted, baseline)


def test_grey_and_bgr_give_the_same_landmarks():
    images = data_path("landmarks/fgnet/images")
    rgb = np.array(Image.open(images / "060A05.jpg").convert("RGB"))
    bgr = np.ascontiguousarray(rgb[:, :, ::-1])
    grey = np.ascontiguousarray(np.array(Image.open(images / "060A05.jpg").convert("L")))
    detector = face.LandmarkDetector.default()
    box = (100, 120, 200, 200)
    # PIL's and OpenCV's grey conversions round differently: equal to within a fraction of a pixel.
    np.testing.assert_allclose(detector.fit(bgr, box), detector.fit(grey, box), atol=1.5)


def test_load_errors_name_the_file(tmp_path):
    with pytest.raises(OSError, match="no_such_model.rsm"):
        face.LandmarkDetector.load(str(tmp_path / "no_such_model.rsm"))
    foreign = tmp_path / "foreign.rsm"
    foreign.write_text("version: 1\nn_points: 68\n{\n}\n")
    with pytest.raises(OSError, match="foreign.rsm.*not a rigsense model file"):
        face.LandmarkDetector.load(str(foreign))


def test_env_override_of_the_default_model(tmp_path, monkeypatch):
    monkeypatch.setenv("RIGSENSE_LANDMARK_MODEL", str(tmp_path / "missing.rsm"))
    with pytest.raises(OSError, match="RIGSENSE_LANDMARK_MODEL"):
        face.LandmarkDetector.default()


def test_empty_image_or_box_raise_value_error():
    detector = face.LandmarkDetector.default()
    grey = np.zeros((120, 160), np.uint8)
    with pytest.raises(ValueError, match="image"):
        detector.fit(np.zeros((0, 0), np.uint8), (10, 10, 50, 50))
    with pytest.raises(ValueError, match="box"):
        detector.fit(grey, (10, 10, 0, 50))
    with pytest.raises(ValueError, match="box"):
        detector.fit(grey, (10, 10, 50))
    with pytest.raises(ValueError, match="image"):
        detector.fit(np.zeros((120, 160), np.float32), (10, 10, 50, 50))
    assert np.isfinite(detector.fit(grey, (10, 10, 50, 50))).all()


def test_landmarks_from_elsewhere_plug_in():
    def facemark(image, box):
        x, y, w, h = box
        return np.tile([x + w / 2.0, y + h / 2.0], (68, 1))

    plugged = face.LandmarkDetector.from_function(facemark)
    shape = plugged.fit(np.zeros((50, 60), np.uint8), (10, 20, 30, 40))
    np.testing.assert_allclose(shape[0], [25.0, 40.0])
    wrong = face.LandmarkDetector.from_function(lambda image, box: np.zeros((5, 2)))
    with pytest.raises(ValueError, match="68"):
        wrong.fit(np.zeros((50, 60), np.uint8), (10, 20, 30, 40))


def _yaws_on_the_simulators_face(detector, yaws_deg):
    """The simulator's face rendered alone 1 m in front of camera0, turned by each yaw (pitch 0);
    -> (true, estimated) yaws seen from the camera (atan2(x, -z) of the face's forward axis), the
    estimate from head_pose on `detector`'s landmarks, as scripts/eval-head-pose-sim measures it."""
    import math

    from rigsense.score import _GAZE_HEAD_FROM_MODEL_HEAD, simulator_face_detector_options
    from rigsense.sim import render, rig, scenario

    K = rig.intrinsics("camera0")
    width, height = rig.image_size("camera0")
    finder = face.FaceDetector(simulator_face_detector_options())
    facing_camera = np.array([[-1.0, 0, 0], [0, 1, 0], [0, 0, -1]])
    def yaw_seen_deg(forward):
        return math.degrees(math.atan2(forward[0], -forward[2]))

    true, estimated = [], []
    for yaw in yaws_deg:
        R = np.asarray(face.rotation_from_euler(math.radians(yaw), 0.0, 0.0)) @ facing_camera
        image = np.full((height, width, 3), 128, np.uint8)
        assert render.draw_face(image, scenario.posed_face(R, np.array([0.0, 0.0, 1.0])), np.eye(4), K)
        grey = image.mean(axis=2).astype(np.uint8)
        found = finder.detect(grey)
        assert found, f"no face at yaw {yaw}"
        x, y, w, h, _ = max(found, key=lambda f: f[2] * f[3])
        pose = face.head_pose(detector.fit(grey, (x, y, w, h)), K)
        assert pose.success
        true.append(yaw_seen_deg(R[:, 2]))
        estimated.append(yaw_seen_deg((np.asarray(pose.R) @ _GAZE_HEAD_FROM_MODEL_HEAD)[:, 2]))
    return np.asarray(true), np.asarray(estimated)


def test_turned_model_follows_a_turned_face_further():
    """The committed model learned from FG-NET's mostly frontal photographs halves a turned face's
    yaw; the one also trained on turned copies of them does less so. Oracle: the rendered face's
    true yaw. Measured on these six poses: slope 0.56 (default) against 0.76 (turned); over
    scripts/eval-head-pose-sim's 27 poses, 0.56 against 0.71."""
    slope = {}
    for name in ("default", "turned"):
        true, estimated = _yaws_on_the_simulators_face(face.LandmarkDetector.named(name), (-40, -30, -20, 20, 30, 40))
        slope[name] = np.polyfit(true, estimated, 1)[0]
    assert slope["turned"] >= 0.65 and slope["turned"] >= slope["default"] + 0.1, slope


def test_named_models_and_the_turned_models_override(tmp_path, monkeypatch):
    grey = np.zeros((120, 120), np.uint8)
    box = (20, 20, 80, 80)
    for name, loader in (("default", face.LandmarkDetector.default), ("", face.LandmarkDetector.default),
                         ("turned", face.LandmarkDetector.turned)):
        np.testing.assert_array_equal(face.LandmarkDetector.named(name).fit(grey, box), loader().fit(grey, box))
    assert face.LandmarkDetector.turned().num_stages == 6 and face.LandmarkDetector.default().num_stages == 5
    assert face.LandmarkDetector.named("").num_stages == 5  # "" is the default, as in C++ and the runner
    with pytest.raises(OSError, match="no_such.rsm"):
        face.LandmarkDetector.named(str(tmp_path / "no_such.rsm"))
    monkeypatch.setenv("RIGSENSE_TURNED_LANDMARK_MODEL", str(tmp_path / "missing.rsm"))
    with pytest.raises(OSError, match="RIGSENSE_TURNED_LANDMARK_MODEL"):
        face.LandmarkDetector.turned()
