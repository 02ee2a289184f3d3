"""rigsense.face front end: detect_faces against OpenCV's cascade, head pose on synthetic
projections of the face model, camera selection, and bad input."""
import math
import numpy as np
import pytest
import cv2
from PIL import Image

import rigsense.face as face
from conftest import data_path

CASCADE = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml"


def _oracle(grey):
    """OpenCV's own detectMultiScale with the same settings (equalised grey, 1.1, 3, 30 px)."""
    cascade = cv2.CascadeClassifier(CASCADE)
    boxes, _, weights = cascade.detectMultiScale3(cv2.equalizeHist(grey), scaleFactor=1.1, minNeighbors=3,
                                                  minSize=(30, 30), outputRejectLevels=True)
    return sorted((tuple(int(v) for v in b), float(w)) for b, w in zip(boxes, np.ravel(weights)))


def test_detect_faces_matches_opencv_on_yale():
    folder = data_path("expressions/yalefaces")
    found = 0
    names = [f"subject{s:02d}.normal" for s in range(1, 16)]
    for name in names:
        grey = np.ascontiguousarray(np.array(Image.open(folder / name).convert("L")))
        faces = face.detect_faces(grey)
        ours = sorted(((x, y, w, h), s) for x, y, w, h, s in faces)
        theirs = _oracle(grey)
        assert [b for b, _ in ours] == [b for b, _ in theirs], name
        np.testing.assert_allclose([s for _, s in ours], [s for _, s in theirs], atol=1e-9)
        scores = [f[4] for f in faces]
        assert scores == sorted(scores, reverse=True)
        found += len(faces) >= 1
    assert found >= 14, f"a face in only {found} of {len(names)} Yale 'normal' images"


def test_detect_faces_bgr_equals_grey():
    folder = data_path("landmarks/fgnet/images")
    bgr = cv2.imread(str(sorted(folder.iterdir())[0]), cv2.IMREAD_COLOR)
    grey = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
    assert face.detect_faces(bgr) == face.detect_faces(grey)


def test_detect_faces_empty_and_bad_input():
    assert face.detect_faces(np.full((240, 320), 128, np.uint8)) == []
    assert face.detect_faces(np.zeros((8, 8), np.uint8)) == []
    with pytest.raises(ValueError, match="image"):
        face.detect_faces(np.zeros((0, 0), np.uint8))
    with pytest.raises(ValueError, match="image"):
        face.detect_faces(np.zeros((50, 50), np.float32))
    options = face.FaceDetectorOptions()
    options.min_neighbors = -1
    with pytest.raises(ValueError, match="min_neighbors"):
        face.detect_faces(np.zeros((50, 50), np.uint8), options)
    options = face.FaceDetectorOptions()
    options.cascade = "/nonexistent/bad_cascade.xml"
    with pytest.raises(OSError, match="bad_cascade.xml"):
        face.detect_faces(np.zeros((50, 50), np.uint8), options)


K = np.array([[800.0, 0, 320], [0, 800.0, 240], [0, 0, 1]])


def _project(R, t, noise_px, rng):
    _, model = face.face_model_points()
    x = model @ R.T + t
    uv = (x @ K.T)[:, :2] / x[:, 2:3]
    return uv + rng.normal(0, noise_px, uv.shape)


def test_head_pose_on_synthetic_projections():
    rng = np.random.default_rng(11)
    errors = []
    for _ in range(200):
        yaw, pitch, roll = np.deg2rad(rng.uniform([-45, -20, -15], [45, 20, 15]))
        R = face.rotation_from_euler(yaw, pitch, roll)
        pose = face.head_pose(_project(R, np.array([0.0, 0.0, 0.7]), 1.0, rng), K)
        assert pose.success
        errors.append(np.rad2deg(np.abs([pose.yaw_rad - yaw, pose.pitch_rad - pitch, pose.roll_rad - roll])))
        # OpenCV's iterative PnP as the peer: same minimiser, same answer.
    assert np.all(np.median(errors, axis=0) <= 2.0), np.median(errors, axis=0)


def test_head_pose_agrees_with_opencv_solvepnp():
    rng = np.random.default_rng(12)
    _, model = face.face_model_points()
    R = face.rotation_from_euler(0.3, -0.1, 0.05)
    uv = _project(R, np.array([0.02, -0.01, 0.8]), 0.5, rng)
    ok, rvec, tvec = cv2.solvePnP(model, uv, K, None, flags=cv2.SOLVEPNP_ITERATIVE)
    assert ok
    R_cv, _ = cv2.Rodrigues(rvec)
    pose = face.head_pose(uv, K)
    np.testing.assert_allclose(face.euler_from_rotation(R_cv), (pose.yaw_rad, pose.pitch_rad, pose.roll_rad),
                               atol=1e-3)
    np.testing.assert_allclose(pose.t_m, tvec.ravel(), atol=1e-4)


def test_head_pose_bad_input():
    with pytest.raises(ValueError, match="landmarks"):
        face.head_pose(np.zeros((5, 2)), K)
    with pytest.raises(ValueError, match="landmarks"):
        face.head_pose(np.zeros((11, 3)), K)
    with pytest.raises(ValueError, match="K"):
        face.head_pose(np.zeros((11, 2)), np.eye(3) * 2)


def test_camera_selector_contract():
    rng = np.random.default_rng(13)
    selector = face.CameraSelector({0: K, 1: K, 2: K})
    assert selector.update({0: None, 1: None}).as_list() == [-1, 0]
    frontal = _project(np.eye(3), np.array([0, 0, 0.8]), 0.0, rng)
    turned = _project(face.rotation_from_euler(0.6, 0, 0), np.array([0, 0, 0.8]), 0.0, rng)
    s = selector.update({0: turned, 1: (frontal, 0.9), 2: None})
    assert s.as_list() == [1, 1]
    assert s.scores[1] > s.scores[0]
    assert abs(s.yaws_rad[0] - 0.6) < 1e-4
    # The default measure is |yaw| (the reports' definition).
    assert face.CameraSelectorOptions().frontal_measure == face.FrontalMeasure.yaw
    assert abs(s.frontal_angles_rad[0] - 0.6) < 1e-4
    assert selector.update({}).as_list() == [1, 0]
    with pytest.raises(ValueError, match="views"):
        selector.update({5: frontal})
    with pytest.raises(ValueError, match="detection_confidence"):
        selector.update({0: (frontal, 2.0)})


def test_camera_selector_line_of_sight_prefers_the_camera_the_face_looks_at():
    """A face 0.4 m right of camera 0's axis, turned to look at camera 0's centre: by the line of
    sight camera 0 sees it frontally; by |yaw| (from the optical axis) it looks turned by 0.46 rad."""
    rng = np.random.default_rng(5)
    t = np.array([0.4, 0, 0.8])
    yaw = math.atan2(0.4, 0.8)
    looking_at_camera = _project(face.rotation_from_euler(yaw, 0, 0), t, 0.0, rng)
    straight = _project(np.eye(3), t, 0.0, rng)  # facing along the optical axis
    options = face.CameraSelectorOptions()
    options.frontal_measure = face.FrontalMeasure.line_of_sight
    s = face.CameraSelector({0: K, 1: K}, options).update({0: looking_at_camera, 1: straight})
    assert abs(s.frontal_angles_rad[0]) < 1e-3 and abs(s.frontal_angles_rad[1] - yaw) < 1e-3
    assert s.id == 0
    s = face.CameraSelector({0: K, 1: K}).update({0: looking_at_camera, 1: straight})  # default: yaw
    assert s.id == 1


def test_camera_selector_takes_images():
    """The issue's contract: update({camera_id: image_or_landmarks}). An image goes through the
    face detector and the committed SDM landmark model (scikit-image's astronaut photo, public domain)."""
    skimage_data = pytest.importorskip("skimage.data")
    photo = np.ascontiguousarray(skimage_data.astronaut()[:, :, ::-1])  # RGB -> BGR, 512 x 512
    blank = np.full_like(photo, 128)
    K_photo = np.array([[600.0, 0, 256], [0, 600.0, 256], [0, 0, 1]])
    selector = face.CameraSelector({0: K_photo, 1: K_photo})
    s = selector.update({0: blank, 1: photo})
    assert s.as_list() == [1, 1]
    assert abs(s.yaws_rad[1]) < 0.35  # a near-frontal portrait
    assert selector.update({0: blank, 1: cv2.cvtColor(blank, cv2.COLOR_BGR2GRAY)}).as_list() == [1, 0]
    landmarks = face.LandmarkDetector.default().fit(photo, max(face.detect_faces(photo), key=lambda f: f[2])[:4])
    assert selector.update({0: (landmarks, 0.9), 1: None}).state == 1  # landmarks and images mix
