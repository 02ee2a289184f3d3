"""rigsense.face front end: detect_faces against OpenCV's cascade, head pose on synthetic
projections of the face model, camera selection, and bad input."""
import math
import re
import numpy as np
import pytest
import cv2
from PIL import Image

import rigsense.face as face
from conftest import data_path

CASCADE = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml"


def _oracle(grey, path=CASCADE):
    """OpenCV's own detectMultiScale with the same settings (equalised grey, 1.1, 3, 30 px)."""
    cascade = cv2.CascadeClassifier(path)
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


LBP_CASCADE = "/usr/share/opencv4/lbpcascades/lbpcascade_frontalface_improved.xml"


def _checked_oracle(grey):
    """CheckedFaceDetector's tiers from OpenCV's two cascades: LBP boxes mapped into alt2's frame
    (width / 0.718, centre up 0.081 of that width), IoU >= 0.5 confirms, the largest first."""
    alt2, lbp = _oracle(grey), _oracle(grey, LBP_CASCADE)
    mapped = []
    for (x, y, w, h), _ in lbp:
        side = w / 0.718
        mapped.append((x + w / 2 - side / 2, y + h / 2 - 0.081 * side - side / 2, side, side))

    def iou(a, b):
        ix = max(0.0, min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0]))
        iy = max(0.0, min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1]))
        return ix * iy / (a[2] * a[3] + b[2] * b[3] - ix * iy)

    faces, used = [], set()
    for box, _ in alt2:
        matches = [i for i, m in enumerate(mapped) if iou(box, m) >= 0.5]
        used.update(matches)
        faces.append((0 if matches else 2, box))
    faces += [(1, tuple(int(round(v)) for v in m)) for i, m in enumerate(mapped) if i not in used]
    return faces


def test_checked_face_detector_matches_the_two_opencv_cascades_on_fgnet():
    folder = data_path("landmarks/fgnet/images")
    tiers = {"both": 0, "checker_only": 1, "primary_only": 2}
    detector = face.CheckedFaceDetector()
    seen = set()
    # 053A01: only the LBP cascade finds the face; 059A14: alt2's largest box is a false face.
    for name in ["001A02.jpg", "015A03.jpg", "030A07.jpg", "049A06.jpg", "053A01.jpg", "059A14.jpg"]:
        grey = cv2.imread(str(folder / name), cv2.IMREAD_GRAYSCALE)
        ours = detector.detect(grey)
        order = [(tiers[f[5]], -f[2] * f[3]) for f in ours]
        assert order == sorted(order), name
        theirs = _checked_oracle(grey)
        assert sorted((tiers[f[5]], f[:4]) for f in ours) == sorted((t, tuple(b)) for t, b in theirs), name
        seen.update(f[5] for f in ours)
    assert seen == set(tiers), seen


def test_checked_face_detector_options_are_checked():
    options = face.CheckedFaceDetectorOptions()
    options.min_iou = 1.5
    with pytest.raises(ValueError, match="min_iou"):
        face.CheckedFaceDetector(options)
    options = face.CheckedFaceDetectorOptions()
    options.checker.cascade = "/nonexistent/bad_checker.xml"
    with pytest.raises(OSError, match="bad_checker.xml"):
        face.CheckedFaceDetector(options)
    options = face.CheckedFaceDetectorOptions()
    options.keep_primary_only = False
    assert face.CheckedFaceDetector(options).detect(np.full((240, 320), 128, np.uint8)) == []
    with pytest.raises(ValueError, match="image"):
        face.CheckedFaceDetector().detect(np.zeros((50, 50), np.float32))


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
    # issue 29: shapes named, never the array; OpenCV's (N, 1, 2) landmarks taken
    with pytest.raises(ValueError, match=re.escape("K: must be a (3, 3) camera matrix, got (4, 4)")):
        face.head_pose(np.zeros((11, 2)), np.eye(4))
    with pytest.raises(ValueError, match=re.escape("landmarks: must have shape (N, 2) or (N, 1, 2), got (11, 3)")):
        face.head_pose(np.zeros((11, 3)), K)


def test_head_pose_takes_opencvs_point_layout():
    rng = np.random.default_rng(13)
    uv = _project(face.rotation_from_euler(0.2, 0.1, 0.0), np.array([0.0, 0.0, 0.7]), 0.5, rng)
    a, b = face.head_pose(uv, K), face.head_pose(uv.reshape(-1, 1, 2), K.tolist())
    assert a.success and (a.yaw_rad, a.pitch_rad, a.roll_rad) == (b.yaw_rad, b.pitch_rad, b.roll_rad)


def _camera_around(azimuth_deg, head):
    """world_from_camera (4, 4): 1 m from `head`, turned about the vertical (y) axis, looking at it."""
    c, s = math.cos(math.radians(azimuth_deg)), math.sin(math.radians(azimuth_deg))
    turn = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = turn, head + turn @ np.array([0.0, 0.0, -1.0])
    return T


def _project_into(world_from_head, head, world_from_camera, noise_px, rng):
    _, model = face.face_model_points()
    camera_from_world = np.linalg.inv(world_from_camera)
    x = (model @ world_from_head.T + head) @ camera_from_world[:3, :3].T + camera_from_world[:3, 3]
    uv = (x @ K.T)[:, :2] / x[:, 2:3]
    return uv + rng.normal(0, noise_px, uv.shape)


def test_head_pose_multi_view_recovers_the_rotation_and_agrees_with_one_camera():
    rng = np.random.default_rng(21)
    head = np.array([0.1, -0.2, 2.0])
    cameras = [_camera_around(a, head) for a in (-40, 0, 40)]
    truth = face.rotation_from_euler(0.25, -0.1, 0.05)
    views = [(_project_into(truth, head, T, 0.0, rng), K, T) for T in cameras]
    joint = face.head_pose_multi_view(views)
    assert joint.success and joint.views_used == 3, joint.message
    assert np.degrees(np.arccos(np.clip((np.trace(np.asarray(joint.world_from_head).T @ truth) - 1) / 2, -1, 1))) < 1e-5
    for T, t in zip(cameras, joint.head_in_camera_m):
        np.testing.assert_allclose(t, (np.linalg.inv(T) @ np.append(head, 1))[:3], atol=1e-6)
    # One noisy view: the joint fit is that camera's own pose (cv2.solvePnP's too), in the world.
    uv = _project_into(truth, head, cameras[1], 1.0, rng)
    one = face.head_pose_multi_view([(uv, K, cameras[1])])
    _, model = face.face_model_points()
    ok, rvec, _ = cv2.solvePnP(model, uv, K, None, flags=cv2.SOLVEPNP_ITERATIVE)
    assert ok and one.success and one.reference_view == 0
    np.testing.assert_allclose(np.asarray(one.world_from_head), cameras[1][:3, :3] @ cv2.Rodrigues(rvec)[0], atol=1e-4)


def test_head_pose_multi_view_bad_input_and_a_disagreeing_view():
    rng = np.random.default_rng(22)
    head = np.array([0.0, 0.0, 2.0])
    cameras = [_camera_around(a, head) for a in (-40, 0, 40)]
    truth = face.rotation_from_euler(0.1, 0.0, 0.0)
    views = [(_project_into(truth, head, T, 0.0, rng), K, T) for T in cameras]
    views[0] = (_project_into(face.rotation_from_euler(1.2, 0, 0), head, cameras[0], 0.0, rng), K, cameras[0])
    joint = face.head_pose_multi_view(views)
    assert joint.success and joint.view_used == [False, True, True] and "views[0] left out" in joint.message
    assert not face.head_pose_multi_view([]).success
    assert face.head_pose_multi_view(views, reference_view=2).reference_view == 2
    with pytest.raises(ValueError, match="reference_view"):
        face.head_pose_multi_view(views, reference_view=5)
    with pytest.raises(ValueError, match=r"views\[1\]"):
        face.head_pose_multi_view([views[1], (np.zeros((5, 2)), K, cameras[1])])
    with pytest.raises(ValueError, match=r"views\[0\]"):
        face.head_pose_multi_view([(views[1][0], K)])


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


def test_detections_are_named_results_with_a_confidence_that_unpack_as_the_old_tuples():
    """Issue 29: detect_faces' faces carry the detector's confidence; (x, y, w, h, score) unpacking stays."""
    grey = cv2.imread(str(data_path("landmarks/fgnet/images") / "001A02.jpg"), cv2.IMREAD_GRAYSCALE)
    faces = face.detect_faces(grey)
    assert faces
    for f in faces:
        assert isinstance(f, face.FaceDetection)
        x, y, w, h, score = f
        assert (x, y, w, h) == f.box == f[:4] and score == f.score == f[4] and len(f) == 5
        assert f == (x, y, w, h, score)
        assert 0 <= f.confidence <= 1
        assert f.confidence == pytest.approx(face.detection_confidence(score))
    assert [tuple(f) for f in face.FaceDetector().detect(grey)] == [tuple(f) for f in faces]
    checked = face.CheckedFaceDetector().detect(grey)
    assert checked
    for f in checked:
        assert isinstance(f, face.CheckedFaceDetection)
        x, y, w, h, score, evidence = f
        assert (x, y, w, h) == f.box and evidence == f.evidence and len(f) == 6
        assert 0 <= f.confidence <= 1
        assert score == (f.checker_score if evidence == "checker_only" else f.primary_score)


def test_detections_pickle():
    import pickle
    grey = cv2.imread(str(data_path("landmarks/fgnet/images") / "001A02.jpg"), cv2.IMREAD_GRAYSCALE)
    for found in (face.detect_faces(grey), face.CheckedFaceDetector().detect(grey)):
        back = pickle.loads(pickle.dumps(found))
        assert back == found and [type(f) for f in back] == [type(f) for f in found]
        assert [f.confidence for f in back] == [f.confidence for f in found]
    checked = pickle.loads(pickle.dumps(face.CheckedFaceDetector().detect(grey)))
    assert all(f.evidence in ("both", "checker_only", "primary_only") for f in checked)


def test_head_pose_result_names_its_units_and_pickles():
    """Issue 29: the repr's yaw_deg / pitch_deg / roll_deg exist as attributes; the result pickles."""
    import pickle
    rng = np.random.default_rng(14)
    pose = face.head_pose(_project(face.rotation_from_euler(0.3, -0.1, 0.05), np.array([0.0, 0.0, 0.7]), 0.5, rng), K)
    assert pose.success
    assert (pose.yaw_deg, pose.pitch_deg, pose.roll_deg) == pytest.approx(
        tuple(np.degrees([pose.yaw_rad, pose.pitch_rad, pose.roll_rad])))
    assert f"yaw_deg={pose.yaw_deg:.6f}" in repr(pose)
    back = pickle.loads(pickle.dumps(pose))
    assert (back.success, back.yaw_rad, back.pitch_rad, back.roll_rad, back.rms_residual_px, back.message) == \
        (pose.success, pose.yaw_rad, pose.pitch_rad, pose.roll_rad, pose.rms_residual_px, pose.message)
    np.testing.assert_array_equal(back.R, pose.R)
    np.testing.assert_array_equal(back.t_m, pose.t_m)
