"""rigsense.draw draws where the geometry says: a projected point's pixel takes the colour, the
head-pose axes end at K (R e_i L + t), a gaze ray's tip at K (eye + L d); draw_rig holds one frustum
per sensor; wrong shapes raise ValueError naming the argument."""
import cv2
import numpy as np
import pytest
from conftest import ROOT

import rigsense.body as body
import rigsense.geometry as geometry
from rigsense import draw

K = np.array([[500.0, 0, 319.5], [0, 500.0, 239.5], [0, 0, 1]])
RIG = ROOT / "examples" / "sessions" / "sim-2s-seed1" / "rig.json"


def black():
    return np.zeros((480, 640, 3), np.uint8)


def pixel(image, uv):
    u, v = int(round(uv[0])), int(round(uv[1]))
    return tuple(int(c) for c in image[v, u])


def near(image, uv, colour, radius=1, tolerance=60):
    """Some pixel within `radius` of uv has (about) `colour` (anti-aliased lines blend at their ends)."""
    u, v = int(round(uv[0])), int(round(uv[1]))
    patch = image[v - radius:v + radius + 1, u - radius:u + radius + 1].reshape(-1, 3).astype(int)
    return bool(np.any(np.all(np.abs(patch - np.array(colour)) <= tolerance, axis=1)))


def rotation(rotvec):
    return cv2.Rodrigues(np.asarray(rotvec, float).reshape(3, 1))[0]


def test_project_matches_opencv():
    rng = np.random.default_rng(0)
    points = rng.uniform([-0.5, -0.5, 1], [0.5, 0.5, 3], (20, 3))
    rvec, t = np.array([0.1, -0.2, 0.05]), np.array([0.05, -0.02, 0.3])
    ours = draw.project(points, K, (rotation(rvec), t))
    theirs = cv2.projectPoints(points, rvec, t, K, None)[0][:, 0]
    np.testing.assert_allclose(ours, theirs, atol=1e-9)
    behind = draw.project([[0, 0, -1.0], [0, 0, 2.0]], K)
    assert np.isnan(behind[0]).all() and np.isfinite(behind[1]).all()
    # A RigidTransform and a 4 x 4 matrix give the same pixels.
    T = geometry.RigidTransform(rotation(rvec), t)
    np.testing.assert_allclose(draw.project(points, K, T), ours, atol=1e-9)
    np.testing.assert_allclose(draw.project(points, K, T.matrix), ours, atol=1e-9)


def test_head_pose_axes_end_at_K_R_e_L_plus_t():
    image = black()
    R, t, L = rotation([0.3, -0.4, 0.2]), np.array([0.02, -0.01, 0.6]), 0.08
    out = draw.draw_head_pose_axes(image, R, t, K, length_m=L)
    assert out is image  # in place
    colours = [(0, 0, 255), (0, 255, 0), (255, 0, 0)]
    origin = K @ t
    assert image[int(round(origin[1] / origin[2])), int(round(origin[0] / origin[2]))].any()
    for i in range(3):
        end = K @ (R[:, i] * L + t)
        assert near(image, end[:2] / end[2], colours[i]), f"axis {i} does not end at K (R e_{i} L + t)"
    # The same from a rotation vector.
    again = draw.draw_head_pose_axes(black(), cv2.Rodrigues(R)[0].ravel(), t, K, length_m=L)
    assert np.array_equal(again, image)


def test_landmarks_faces_and_eyes_land_on_their_pixels():
    image = black()
    rng = np.random.default_rng(1)
    points = rng.uniform([100, 100], [540, 380], (68, 2))
    draw.draw_landmarks(image, points, colour=(0, 255, 0), connect=True)
    for p in points:
        assert pixel(image, p) == (0, 255, 0)
    # The contours are the FG-NET layout's (include/rigsense/face/landmarks.hpp): on points laid
    # round a circle in index order, a contour's neighbours are joined, a pupil and the jaw's end
    # are not.
    angle = 2 * np.pi * np.arange(68) / 68
    ring = np.c_[320 + 200 * np.cos(angle), 240 + 200 * np.sin(angle)]
    image = draw.draw_landmarks(black(), ring, colour=(0, 255, 0), connect=True, thickness=1, radius=1)
    middle = lambda i, j: (ring[i] + ring[j]) / 2  # noqa: E731
    for i, j in [(0, 1), (13, 14), (15, 16), (20, 15), (27, 28), (30, 27), (32, 33), (37, 38), (44, 45),
                 (48, 49), (59, 48), (60, 61), (65, 60)]:
        assert near(image, middle(i, j), (0, 255, 0), tolerance=120), (i, j)
    for i, j in [(14, 15), (30, 31), (31, 32), (35, 36), (36, 37), (45, 46), (47, 48), (65, 66), (66, 67)]:
        assert not image[int(round(middle(i, j)[1])), int(round(middle(i, j)[0]))].any(), (i, j)
    # Several faces at once: (F, 68, 2).
    two = draw.draw_landmarks(black(), np.stack([points, points + 5]))
    assert pixel(two, points[0] + 5) == (0, 255, 0)

    image = black()
    draw.draw_faces(image, [[50, 60, 100, 80]], ids=[3], confidences=[0.87], colour=(255, 200, 0))
    # x, y, w, h as cv::Rect: the last column and row are x + w - 1, y + h - 1
    assert pixel(image, (50, 100)) == (255, 200, 0) and pixel(image, (149, 139)) == (255, 200, 0)
    assert not image[100, 151:].any() and not image[141:, 100].any()
    assert image[40:56, 50:150].any()  # the label above the box
    assert not image[70:130, 60:140].any()  # the box is not filled

    class Detection:  # rigsense.face.FaceDetection's box and confidence
        box, confidence = (200, 200, 40, 40), 0.5
    draw.draw_faces(image, [Detection()])
    assert pixel(image, (200, 220)) == (255, 200, 0)

    image = black()
    draw.draw_eyes(image, [[300, 200], [360, 202]], radii=[9, 11], colour=(0, 0, 255))
    assert pixel(image, (300, 200)) == (0, 0, 255) and pixel(image, (360, 202)) == (0, 0, 255)
    assert near(image, (309, 200), (0, 0, 255)) and near(image, (360, 191), (0, 0, 255))
    assert not image[200, 320:340].any()


def test_gaze_ray_tip_is_the_projected_point():
    eyes = np.array([[-0.03, 0.0, 0.6], [0.03, 0.0, 0.6]])
    d = np.array([0.3, 0.2, -0.9])
    d /= np.linalg.norm(d)
    image = draw.draw_gaze(black(), eyes, directions=d, K=K, length_m=0.1, colour=(0, 255, 255))
    for e in eyes:
        start, tip = K @ e, K @ (e + 0.1 * d)
        assert near(image, start[:2] / start[2], (0, 255, 255))
        assert near(image, tip[:2] / tip[2], (0, 255, 255))
    # The same eyes and ray given in a world frame with cam_from_world.
    cam_from_world = geometry.RigidTransform(rotation([0.0, 0.5, 0.1]), [0.1, 0.0, 0.2])
    world_from_cam = cam_from_world.inverse()
    again = draw.draw_gaze(black(), world_from_cam.apply(eyes), directions=d @ np.asarray(world_from_cam.R).T,
                           K=K, cam_from_world=cam_from_world, length_m=0.1, colour=(0, 255, 255))
    for e in eyes:
        start, tip = K @ e, K @ (e + 0.1 * d)
        assert near(again, start[:2] / start[2], (0, 255, 255)) and near(again, tip[:2] / tip[2], (0, 255, 255))
    # (not pixel-equal: an end at x.5 may round either way after the round trip through the world)
    assert abs(np.count_nonzero(again) - np.count_nonzero(image)) < 0.1 * np.count_nonzero(image)
    # 2-D eyes and the extractor's angles: pitch > 0 is down, yaw > 0 towards the image's left.
    image = draw.draw_gaze(black(), [[320, 240]], angles_rad=[[0.0, 0.3]], length_px=100)
    assert near(image, (320, 240 + 100 * np.sin(0.3)), (0, 255, 255), radius=2)
    image = draw.draw_gaze(black(), [[320, 240]], angles_rad=[[0.4, 0.0]], length_px=100)
    assert near(image, (320 - 100 * np.sin(0.4), 240), (0, 255, 255), radius=2)
    assert not image[:, 330:].any()
    np.testing.assert_allclose(draw.direction_from_angles([[0.0, 0.0]]), [[0, 0, -1]], atol=1e-12)


def test_skeleton_projected_from_3d_and_from_keypoints():
    rng = np.random.default_rng(2)
    joints_in_kinect = rng.uniform([-0.4, -0.4, 1.5], [0.4, 0.4, 2.5], (10, 3))
    cam_from_kinect = geometry.RigidTransform(rotation([0.05, -0.1, 0.0]), [0.1, 0.05, -0.2])
    image = draw.draw_skeleton(black(), joints_in_kinect, "upper_body", K=K, cam_from_joints=cam_from_kinect,
                               colour=(255, 0, 0), joint_colour=(0, 0, 255))
    px = draw.project(joints_in_kinect, K, cam_from_kinect)
    for p in px:
        assert pixel(image, p) == (0, 0, 255)
    for i, j in draw.BONES["upper_body"]:
        middle = (px[i] + px[j]) / 2
        assert near(image, middle, (255, 0, 0)) or near(image, middle, (0, 0, 255))

    # BlazePose keypoints (x, y, confidence): a joint under min_confidence is left out with its bones.
    assert len(body.pose_keypoint_names()) == 33
    grid = np.stack(np.meshgrid(np.arange(8) * 70 + 60, np.arange(5) * 80 + 60), -1).reshape(-1, 2)
    keypoints = np.c_[rng.permutation(grid)[:33], np.ones(33)]  # joints 70 px apart at least
    left_wrist = body.pose_keypoint_names().index("left_wrist")
    keypoints[left_wrist, 2] = 0.1
    image = draw.draw_skeleton(black(), keypoints, joint_colour=(0, 0, 255), colour=(255, 0, 0))
    assert pixel(image, keypoints[left_wrist]) != (0, 0, 255)
    for k in range(33):
        if k != left_wrist:
            assert pixel(image, keypoints[k]) == (0, 0, 255), k
    lone = draw.draw_skeleton(black(), keypoints[:, :2], "blazepose", confidence=keypoints[:, 2],
                              joint_colour=(0, 0, 255), colour=(255, 0, 0))
    assert np.array_equal(lone, image)

    class Person:  # rigsense.body.DetectedPerson: (33, 3) keypoints, taken as BlazePose
        pass
    person = Person()
    person.keypoints = keypoints
    assert np.array_equal(draw.draw_skeleton(black(), person, joint_colour=(0, 0, 255), colour=(255, 0, 0)), image)
    # Every project joint set has its bones within its joints.
    for name in ("upper_body", "kinect_v1", "kinect_v2", "azure_kinect"):
        n = len(body.joint_names(name))
        assert all(0 <= i < n and 0 <= j < n for i, j in draw.BONES[name]), name
        draw.draw_skeleton(black(), np.full((n, 2), 100.0), name)


def test_objects_at_their_projected_positions():
    cam_from_world = geometry.RigidTransform(rotation([0.6, 0.0, 0.0]), [0.0, 0.3, 0.5])
    toys = np.array([[-0.15, 0.0, 0.5], [0.16, 0.0, 0.45]])
    image = draw.draw_objects(black(), toys, ids=[4, 7], K=K, cam_from_world=cam_from_world)
    px = draw.project(toys, K, cam_from_world)
    for p in px:
        assert pixel(image, p) != (0, 0, 0)
    assert pixel(image, px[0]) != pixel(image, px[1])  # a colour per id
    image = draw.draw_objects(black(), px, ids=[4, 7], colour=(10, 200, 30), radius=10)
    assert near(image, px[0] + [10, 0], (10, 200, 30)) and pixel(image, px[1]) == (10, 200, 30)


def test_draw_rig_has_one_frustum_per_sensor(tmp_path):
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    rig = geometry.load_rig(str(RIG))
    table = [[-0.45, -0.05, 0.25], [0.45, -0.05, 0.25], [0.45, -0.05, 0.7], [-0.45, -0.05, 0.7]]
    skeleton = np.random.default_rng(3).uniform(-0.3, 0.3, (10, 3)) + [0, 0.2, 1.0]
    fig = draw.draw_rig(rig, table=table, skeletons=skeleton, path=tmp_path / "rig.png")
    ax = fig.axes[0]
    frusta = {c.get_label(): c for c in ax.collections if isinstance(c, Line3DCollection)}
    ids = [s.id for s in rig.sensors]
    assert set(ids) <= set(frusta) and len(frusta) == len(ids) + 1  # + the skeleton
    assert "skeleton 0" in frusta
    assert [c.get_label() for c in ax.collections if isinstance(c, Poly3DCollection)] == ["table"]
    for sensor in rig.sensors:
        segments = frusta[sensor.id].get_segments() if hasattr(frusta[sensor.id], "get_segments") else None
        assert segments is None or len(segments) == 8  # apex to 4 corners, the 4 image edges
        t = np.asarray(sensor.world_from_sensor.t)
        # up='y': the plot's axes are the world's (z, x, y); the apex is the sensor's centre.
        apex = np.asarray(frusta[sensor.id]._segments3d[0])[0]
        np.testing.assert_allclose(apex, [t[2], t[0], t[1]], atol=1e-9)
    assert (tmp_path / "rig.png").stat().st_size > 5000
    # A rig file's path works too.
    fig = draw.draw_rig(str(RIG), up="-y", depth_m=0.2)
    assert len([c for c in fig.axes[0].collections if isinstance(c, Line3DCollection)]) == len(ids)


def bad_calls():
    img = black()
    return [
        ("image", lambda: draw.draw_faces(np.zeros((480, 640), np.uint8), [[0, 0, 1, 1]])),
        ("image", lambda: draw.draw_eyes(np.zeros((48, 64, 3), np.float32), [[1, 1]])),
        ("image", lambda: draw.draw_landmarks(black()[:, ::-1], [[1, 1]])),
        ("boxes", lambda: draw.draw_faces(img, [[0, 0, 1]])),
        ("ids", lambda: draw.draw_faces(img, [[0, 0, 1, 1]], ids=[1, 2])),
        ("confidences", lambda: draw.draw_faces(img, [[0, 0, 1, 1]], confidences=[1, 2])),
        ("landmarks", lambda: draw.draw_landmarks(img, np.zeros((68, 3)))),
        ("landmarks", lambda: draw.draw_landmarks(img, np.zeros((20, 2)), connect=True)),
        ("centres", lambda: draw.draw_eyes(img, np.zeros((2, 3)))),
        ("radii", lambda: draw.draw_eyes(img, np.zeros((2, 2)), radii=[1, 2, 3])),
        ("eyes", lambda: draw.draw_gaze(img, np.zeros((2, 4)), directions=np.zeros((2, 3)))),
        ("directions", lambda: draw.draw_gaze(img, np.zeros((2, 3)), directions=np.zeros((2, 2)), K=K)),
        ("directions", lambda: draw.draw_gaze(img, np.zeros((2, 3)), K=K)),
        ("angles_rad", lambda: draw.draw_gaze(img, np.zeros((2, 2)), angles_rad=np.zeros((3,)))),
        ("K", lambda: draw.draw_gaze(img, np.ones((2, 3)), directions=np.ones((2, 3)))),
        ("K", lambda: draw.draw_head_pose_axes(img, np.eye(3), [0, 0, 1], np.eye(2))),
        ("R", lambda: draw.draw_head_pose_axes(img, np.eye(4), [0, 0, 1], K)),
        ("t", lambda: draw.draw_head_pose_axes(img, np.eye(3), [0, 1], K)),
        ("joints", lambda: draw.draw_skeleton(img, np.zeros((11, 2)))),
        ("joints", lambda: draw.draw_skeleton(img, np.zeros((10, 4)))),
        ("joints", lambda: draw.draw_skeleton(img, np.zeros((33, 2)), "upper_body")),
        ("joint_set", lambda: draw.draw_skeleton(img, np.zeros((10, 2)), "kinect_v9")),
        ("cam_from_joints", lambda: draw.draw_skeleton(img, np.zeros((10, 3)), K=K, cam_from_joints=np.eye(5))),
        ("positions", lambda: draw.draw_objects(img, np.zeros((2, 5)))),
        ("ids", lambda: draw.draw_objects(img, np.zeros((2, 2)), ids=[1])),
        ("K", lambda: draw.draw_objects(img, np.ones((2, 3)))),
        ("rig", lambda: draw.draw_rig(42)),
        ("table", lambda: draw.draw_rig(str(RIG), table=np.zeros((4, 2)))),
        ("skeletons", lambda: draw.draw_rig(str(RIG), skeletons=np.zeros((10, 2)))),
        ("up", lambda: draw.draw_rig(str(RIG), up="w")),
        ("thickness", lambda: draw.draw_eyes(img, [[1, 1]], thickness=0)),
        ("colour", lambda: draw.draw_eyes(img, [[1, 1]], colour=(1, 2))),
    ]


@pytest.mark.parametrize("index", range(len(bad_calls())))
def test_bad_shapes_name_the_argument(index):
    argument, call = bad_calls()[index]
    with pytest.raises(ValueError, match=rf"^{argument}: "):
        call()


def test_the_runner_report_draws_the_sessions_rig(tmp_path):
    from rigsense import rig as rig_module

    run = tmp_path / "run"
    run.mkdir()
    (run / "status.json").write_text('{"frame_sets": 0, "messages": 0, "latency_ms": {}, "streams": {}}')
    report = rig_module.write_report(run, RIG.parent).read_text()
    assert "![rig](rig.png)" in report and (run / "rig.png").stat().st_size > 5000
    # Without a session there is no rig to draw.
    other = tmp_path / "other"
    other.mkdir()
    (other / "status.json").write_text((run / "status.json").read_text())
    assert "rig.png" not in rig_module.write_report(other).read_text()


def extractor_row(face_id=0, success=1):
    """A row of rigsense-extract's table (docs/extract.md), as csv.DictReader gives it: strings."""
    angle = 2 * np.pi * np.arange(68) / 68
    row = {"frame": "0", "face_id": str(face_id), "success": str(success), "stage": "photo", "confidence": "0.9",
           "box_x": "220", "box_y": "140", "box_w": "200", "box_h": "200", "pose_success": "1",
           "pose_Rx": "0.1", "pose_Ry": "-0.2", "pose_Rz": "0.05", "pose_Tx": "0.01", "pose_Ty": "0.0",
           "pose_Tz": "0.6", "eye_left_success": "1", "eye_left_x": "280.4", "eye_left_y": "200.2",
           "eye_left_radius_px": "6", "eye_right_success": "0", "eye_right_x": "nan", "eye_right_y": "nan",
           "gaze_success": "1", "gaze_cam_x": "0.3", "gaze_cam_y": "0.1", "gaze_cam_z": "-0.95"}
    for i in range(68):
        row[f"x_{i}"], row[f"y_{i}"] = str(320 + 90 * np.cos(angle[i])), str(240 + 90 * np.sin(angle[i]))
    return row


def test_draw_extracted_draws_a_row_with_the_helpers():
    row = extractor_row()
    image = draw.draw_extracted(black(), row)  # K: the extractor's guess, fx = 500, the image's centre
    K_guess = np.array([[500.0, 0, 319.5], [0, 500.0, 239.5], [0, 0, 1]])
    same = black()
    draw.draw_faces(same, [[220, 140, 200, 200]], labels=["id 0  0.90  photo"])
    landmarks = np.array([[float(row[f"x_{i}"]), float(row[f"y_{i}"])] for i in range(68)])
    draw.draw_landmarks(same, landmarks)
    draw.draw_head_pose_axes(same, [0.1, -0.2, 0.05], [0.01, 0.0, 0.6], K_guess)
    draw.draw_eyes(same, [[280.4, 200.2]], radii=6)
    draw.draw_gaze(same, [[280.4, 200.2]], directions=[0.3, 0.1, -0.95], length_px=0.6 * 200)
    assert np.array_equal(image, same)
    # A face without landmarks: its box in red, nothing else; a lost frame (face_id -1): nothing.
    failed = draw.draw_extracted(black(), [extractor_row(success=0), extractor_row(face_id=-1)])
    assert pixel(failed, (220, 240)) == (0, 0, 255) and not failed[150:330, 230:410].any()
    with pytest.raises(ValueError, match="^rows: "):
        draw.draw_extracted(black(), [[1, 2, 3]])


def test_draw_extracted_equals_the_commands_annotate(tmp_path):
    """rigsense-extract --annotate (src/apps/extract/annotate.cpp) and draw_extracted on its CSV rows
    draw the same pixels: the Python helpers are the C++ overlay's counterpart."""
    import csv
    import subprocess

    from conftest import app_path

    extract = app_path("rigsense-extract")
    frames = tmp_path / "frames"
    frames.mkdir()
    for path in sorted((RIG.parent / "camera0" / "colour").glob("*.jpg"))[:3]:
        cv2.imwrite(str(frames / (path.stem + ".png")), cv2.imread(str(path)))  # PNG: lossless annotated frames
    K_rig = np.asarray(geometry.load_rig(str(RIG)).sensor("camera0").colour.K)
    subprocess.run([str(extract), str(frames), "--out", str(tmp_path / "out"), "--annotate", "--quiet",
                    "--fx", str(K_rig[0, 0]), "--fy", str(K_rig[1, 1]), "--cx", str(K_rig[0, 2]),
                    "--cy", str(K_rig[1, 2])], check=True, timeout=120)
    rows = list(csv.DictReader(open(tmp_path / "out" / "frames.csv")))
    assert rows and any(r["success"] == "1" and r["gaze_success"] == "1" for r in rows)
    for source in sorted({r["source"] for r in rows}):
        raw = cv2.imread(str(frames / source))
        ours = draw.draw_extracted(raw.copy(), [r for r in rows if r["source"] == source], K=K_rig)
        theirs = cv2.imread(str(tmp_path / "out" / "frames_annotated" / source))
        assert np.any(theirs != raw), source
        differ = np.any(ours != theirs, axis=2)
        assert differ.sum() <= 20, f"{source}: {differ.sum()} pixels differ from --annotate's"


def test_blazepose_people_of_the_pose_estimator(tmp_path):
    """PoseEstimator's people (33 BlazePose keypoints) drawn as they come: each keypoint it is
    confident of is a joint dot, the others are left out."""
    if not (ROOT / "models" / "pose" / "pose_landmark_full.onnx").exists():
        pytest.skip("models/pose/pose_landmark_full.onnx absent (scripts/fetch-pose-model)")
    skimage_data = pytest.importorskip("skimage.data")
    bgr = np.ascontiguousarray(cv2.cvtColor(skimage_data.astronaut(), cv2.COLOR_RGB2BGR))
    people = body.PoseEstimator.default().detect(bgr)
    assert people
    drawn = draw.draw_skeleton(bgr.copy(), people[0], joint_colour=(255, 0, 255), colour=(255, 255, 0))
    keypoints = np.asarray(people[0].keypoints)
    confident = keypoints[:, 2] >= 0.5
    assert confident.sum() >= 5
    for x, y, _ in keypoints[confident]:
        assert pixel(drawn, (x, y)) == (255, 0, 255)
    unsure = [k for k in np.flatnonzero(~confident)
              if np.all(np.isfinite(keypoints[k, :2])) and 0 <= keypoints[k, 0] < 512 and 0 <= keypoints[k, 1] < 512
              and np.min(np.linalg.norm(keypoints[confident, :2] - keypoints[k, :2], axis=1)) > 6]
    assert all(pixel(drawn, keypoints[k]) != (255, 0, 255) for k in unsure)


def test_draw_extracted_draws_the_body_rows_as_the_commands_annotate(tmp_path):
    """With --body, draw_extracted on a photograph's face and body rows draws what --annotate drew."""
    import csv
    import subprocess

    from conftest import app_path, data_path

    if not (ROOT / "models" / "pose" / "pose_landmark_full.onnx").exists():
        pytest.skip("models/pose/pose_landmark_full.onnx absent (scripts/fetch-pose-model)")
    photo = data_path("people/mpii") / "052475643.jpg"
    if not photo.exists():
        pytest.skip(f"{photo} absent")
    frames = tmp_path / "frames"
    frames.mkdir()
    cv2.imwrite(str(frames / "people.png"), cv2.imread(str(photo)))  # PNG: lossless annotated frames
    subprocess.run([str(app_path("rigsense-extract")), str(frames), "--out", str(tmp_path / "out"), "--annotate",
                    "--body", "--quiet"], check=True, timeout=180)
    faces = list(csv.DictReader(open(tmp_path / "out" / "frames.csv")))
    bodies = list(csv.DictReader(open(tmp_path / "out" / "frames.bodies.csv")))
    assert sum(int(r["person_id"]) >= 0 for r in bodies) >= 1
    raw = cv2.imread(str(frames / "people.png"))
    ours = draw.draw_extracted(raw.copy(), faces + bodies)
    theirs = cv2.imread(str(tmp_path / "out" / "frames_annotated" / "people.png"))
    without_bodies = draw.draw_extracted(raw.copy(), faces)
    assert np.any(ours != without_bodies)  # the skeletons were drawn
    differ = np.any(ours != theirs, axis=2)
    assert differ.sum() <= 20, f"{differ.sum()} pixels differ from --annotate's"
