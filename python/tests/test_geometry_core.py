"""rigsense.geometry from Python: closed forms, OpenCV as the oracle, real RGB-D frames, bad input."""
import json
import re

import numpy as np
import pytest

import rigsense
import rigsense.geometry as g
from conftest import data_path

K = np.array([[525.0, 0.0, 319.5], [0.0, 525.0, 239.5], [0.0, 0.0, 1.0]])


def random_depth_mm(seed=0, shape=(480, 640), invalid=0.1):
    rng = np.random.default_rng(seed)
    depth = rng.integers(300, 9000, size=shape).astype(np.uint16)
    depth[rng.random(shape) < invalid] = 0
    return depth


def test_backproject_equals_eq_5_2():
    depth = random_depth_mm()
    cloud = g.backproject(depth, K, depth_scale=1000.0)
    assert cloud.shape == (480, 640, 3) and cloud.dtype == np.float32
    v, u = np.mgrid[0:480, 0:640]
    z = depth / 1000.0
    expected = np.dstack([(u - 319.5) * z / 525.0, (v - 239.5) * z / 525.0, z])
    valid = depth > 0
    np.testing.assert_allclose(cloud[valid], expected[valid], atol=1e-5)
    assert np.isnan(cloud[~valid]).all()


def test_backproject_matches_opencv_depth_to_3d():
    cv2 = pytest.importorskip("cv2")
    if not hasattr(cv2, "rgbd"):
        pytest.skip("this cv2 has no rgbd module")
    depth = random_depth_mm(seed=1)
    ours = g.backproject(depth, K, depth_scale=1000.0)
    theirs = cv2.rgbd.depthTo3d(depth, K.astype(np.float32))
    valid = depth > 0
    np.testing.assert_allclose(ours[valid], theirs[valid], atol=1e-5)


def test_float_metres_and_ranges():
    depth = np.full((4, 6), 2.0, np.float32)
    depth[0, :4] = [np.nan, 0.0, 12.0, 0.2]
    cloud = g.backproject(depth, K, min_depth_m=0.3, max_depth_m=10.0)
    assert np.isnan(cloud[0, :4]).all()
    assert np.isfinite(cloud[1:]).all()


def test_arrays_that_went_through_pickle_are_accepted_and_a_swapped_byte_order_is_named():
    # A pickled (or multiprocessing-sent) array carries an equal but distinct dtype object; the
    # bindings once compared dtypes by identity and refused it ("must have dtype uint16, got uint16").
    import pickle

    from rigsense import face

    depth = random_depth_mm(seed=3, shape=(6, 8))
    unpickled = pickle.loads(pickle.dumps(depth))
    assert unpickled.dtype is not depth.dtype
    np.testing.assert_array_equal(g.backproject(unpickled, K, depth_scale=1000.0),
                                  g.backproject(depth, K, depth_scale=1000.0))
    gray = pickle.loads(pickle.dumps(np.full((40, 60), 128, np.uint8)))
    assert np.isfinite(face.eye_centre(gray, (10, 10, 30, 20))[:3]).all()
    with pytest.raises(ValueError, match="depth: must have dtype uint16 or float32, got >u2"):
        g.backproject(depth.astype(">u2"), K, depth_scale=1000.0)


def test_image_views_with_strides_are_copied_and_give_what_their_contiguous_copies_give():
    # A crop, a step, a channel flip (rgb[:, :, ::-1]) or Fortran order is not C-contiguous; the
    # image bindings copy such a view, as the point-array bindings convert theirs, instead of
    # refusing it. Reading the parent's buffer with the wrong step would give other numbers.
    from rigsense import face

    depth = random_depth_mm(seed=4, shape=(12, 16))
    for view in (depth[::2, ::2], depth[2:10, 3:13], np.asfortranarray(depth)):
        assert not view.flags["C_CONTIGUOUS"]
        np.testing.assert_array_equal(g.backproject(view, K, depth_scale=1000.0),
                                      g.backproject(np.ascontiguousarray(view), K, depth_scale=1000.0))
    rng = np.random.default_rng(5)
    gray = cv2_blur(rng.integers(0, 256, size=(90, 120), dtype=np.uint8))
    crop = gray[7:77, 11:101]
    assert face.eye_centre(crop, (15, 15, 50, 30)) == face.eye_centre(np.ascontiguousarray(crop), (15, 15, 50, 30))
    assert face.eye_centre(crop, (15, 15, 50, 30)) != face.eye_centre(gray, (15, 15, 50, 30))
    from rigsense import tracking

    scene = np.full((120, 160, 3), 60, np.uint8)  # a white table with a red and a blue toy (BGR)
    scene[30:100, 20:140] = 235
    scene[50:65, 40:60] = (0, 0, 200)
    scene[60:80, 90:110] = (200, 40, 0)
    flipped = scene[:, :, ::-1]  # RGB <-> BGR: the toys change colour, the table does not
    found, copied = tracking.detect_table_objects(flipped), tracking.detect_table_objects(np.ascontiguousarray(flipped))
    assert found.table_found and np.array_equal(found.table_mask, copied.table_mask)
    assert np.array_equal(found.object_mask, copied.object_mask) and np.array_equal(found.centres, copied.centres)


def cv2_blur(image):
    import cv2

    return cv2.GaussianBlur(image, (0, 0), 2.0)


def test_rigid_transform_frames_and_numpy():
    rng = np.random.default_rng(2)
    world_from_cam = g.RigidTransform.from_axis_angle(rng.normal(size=3), rng.normal(size=3))
    points_in_cam = rng.normal(size=(10, 3))
    points_in_world = world_from_cam * points_in_cam
    np.testing.assert_allclose(points_in_world, points_in_cam @ world_from_cam.R.T + world_from_cam.t)
    np.testing.assert_allclose(world_from_cam.inverse().apply(points_in_world), points_in_cam, atol=1e-12)
    identity = world_from_cam * world_from_cam.inverse()
    np.testing.assert_allclose(identity.matrix, np.eye(4), atol=1e-12)
    q = world_from_cam.quaternion
    again = g.RigidTransform.from_quaternion(q, world_from_cam.t)
    assert world_from_cam.rotation_angle_to(again) < 1e-12
    np.testing.assert_allclose(g.RigidTransform.from_matrix(world_from_cam.matrix).R, world_from_cam.R)


def test_camera_projection_matches_opencv_with_distortion():
    cv2 = pytest.importorskip("cv2")
    dist = [0.207966, -0.586138, 0.000722, 0.001048, 0.498570]
    Kc = np.array([[518.86, 0, 325.58], [0, 519.47, 253.74], [0, 0, 1.0]])
    camera = g.PinholeCamera(Kc, dist, 640, 480)
    rng = np.random.default_rng(3)
    points = np.column_stack([rng.uniform(-0.5, 0.5, 50), rng.uniform(-0.4, 0.4, 50), rng.uniform(1, 4, 50)])
    points[:, :2] *= points[:, 2:]
    ours = camera.project(points)
    theirs, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), Kc, np.array(dist))
    np.testing.assert_allclose(ours, theirs.reshape(-1, 2), atol=1e-8)
    np.testing.assert_allclose(camera.unproject(ours, points[:, 2]), points, atol=1e-7)


def test_point_at_reference_depth_eq_5_4():
    camera = g.PinholeCamera(K, None, 640, 480)
    world_from_cam = g.RigidTransform.from_axis_angle([0.0, 0.3, 0.0], [0.5, 0.0, 0.0])
    head_in_world = world_from_cam * np.array([0.1, -0.05, 2.0])
    pixel = camera.project((world_from_cam.inverse() * head_in_world).reshape(1, 3))[0]
    np.testing.assert_allclose(g.point_at_reference_depth(pixel, camera, world_from_cam, head_in_world), head_in_world)
    behind = world_from_cam * np.array([0.0, 0.0, -1.0])
    assert g.point_at_reference_depth(pixel, camera, world_from_cam, behind) is None


@pytest.mark.parametrize(
    "call, needle",
    [
        (lambda: g.backproject(np.zeros((4, 4), np.int32), K), "depth: must have dtype uint16 or float32"),
        (lambda: g.backproject(np.zeros((4, 4, 3), np.uint16), K), "depth: has an unsupported channel count"),
        (lambda: g.backproject(np.zeros((0, 4), np.uint16), K), "depth: is empty"),
        (lambda: g.backproject(np.zeros((4, 4), np.uint16), np.diag([np.nan, 1.0, 1.0])), "K"),
        (lambda: g.backproject(np.zeros((4, 4), np.uint16), K, depth_scale=0.0), "depth_scale"),
        (lambda: g.register_depth(np.zeros((4, 4), np.uint16), K, K, np.eye(4), (0, 4)), "color_size"),
        (lambda: g.register_depth(np.zeros((4, 4), np.uint16), K, K, np.ones((4, 4)), (4, 4)), "color_from_depth"),
        (lambda: g.RigidTransform(np.diag([1.0, 1.0, -1.0]), np.zeros(3)), "rotation"),
        # issue 29: a wrong shape names the argument, the expected and the received shape
        (lambda: g.backproject(np.zeros((4, 4), np.uint16), np.eye(4)), "K: must be a (3, 3) camera matrix, got (4, 4)"),
        (lambda: g.PinholeCamera(K.ravel()), "K: must be a (3, 3) camera matrix, got (9,)"),
        (lambda: g.PinholeCamera("K"), "K: must be a (3, 3) camera matrix, got str"),
        (lambda: g.register_depth(np.zeros((4, 4), np.uint16), K, K[:2], np.eye(4), (4, 4)),
         "K_color: must be a (3, 3) camera matrix, got (2, 3)"),
        (lambda: g.PinholeCamera(K, np.zeros((2, 5))), "dist: must be up to 8 coefficients"),
        (lambda: g.PinholeCamera(K, np.zeros(14)), "dist: takes up to 8 coefficients"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, needle):
    with pytest.raises(ValueError, match=re.escape(needle)):
        call()


def test_rig_file_errors_are_file_errors(tmp_path):
    bad = tmp_path / "rig.json"
    bad.write_text('{"version": 7, "sensors": []}')
    with pytest.raises(rigsense.FileError, match="unknown version 7"):
        g.load_rig(str(bad))
    with pytest.raises(OSError):
        g.load_rig(str(tmp_path / "missing.json"))


def read_nyu_pair():
    folder = data_path("rgbd/open3d_testdata/RGBD/other_formats")
    calibration = json.loads(data_path("rgbd/intrinsics.json").read_text())["open3d_testdata/RGBD/other_formats/NYU_*"]
    raw = (folder / "NYU_depth.pgm").read_bytes()
    header = re.match(rb"P5\s+(\d+)\s+(\d+)\s+(\d+)\s", raw)
    disparity = np.frombuffer(raw[header.end():header.end() + 640 * 480 * 2], dtype="<u2").reshape(480, 640)
    with np.errstate(divide="ignore"):
        depth = 351.3 / (1092.5 - disparity.astype(np.float64))
    depth[(disparity >= 2047) | (depth <= 0) | (depth > 10)] = np.nan
    return folder, calibration, depth.astype(np.float32)


def test_nyu_registration_aligns_depth_edges_with_colour_edges():
    cv2 = pytest.importorskip("cv2")
    folder, cal, depth = read_nyu_pair()
    colour = cv2.imread(str(folder / "NYU_color.ppm"))
    grey = cv2.GaussianBlur(cv2.cvtColor(colour, cv2.COLOR_BGR2GRAY), (5, 5), 1.5)
    distance = cv2.distanceTransform((cv2.Canny(grey, 40, 100) == 0).astype(np.uint8), cv2.DIST_L2, 3)

    def edge_distance(d):
        finite = np.isfinite(d)
        filled = np.nan_to_num(d)
        jumps = np.zeros(d.shape, bool)
        jumps[:, :-1] |= finite[:, :-1] & finite[:, 1:] & (np.abs(filled[:, :-1] - filled[:, 1:]) > 0.1 * np.minimum(filled[:, :-1], filled[:, 1:]))
        jumps[:-1] |= finite[:-1] & finite[1:] & (np.abs(filled[:-1] - filled[1:]) > 0.1 * np.minimum(filled[:-1], filled[1:]))
        jumps[:20] = jumps[-20:] = False
        jumps[:, :20] = jumps[:, -20:] = False
        return distance[jumps].mean()

    def camera(c):
        return np.array([[c["fx"], 0, c["cx"]], [0, c["fy"], c["cy"]], [0, 0, 1.0]]), [c[k] for k in ("k1", "k2", "p1", "p2", "k3")]

    K_depth, dist_depth = camera(cal["depth"])
    K_colour, dist_colour = camera(cal["rgb"])
    toolbox = g.RigidTransform.from_approximate_rotation(np.array(cal["depth_to_rgb"]["R"]), np.array(cal["depth_to_rgb"]["t_m"]))
    registered = g.register_depth(depth, K_depth, K_colour, toolbox.inverse(), (640, 480),
                                  dist_depth=dist_depth, dist_color=dist_colour)
    assert registered.shape == (480, 640)
    assert edge_distance(registered) < 0.6 * edge_distance(depth)


def test_wrong_shapes_never_print_the_array_and_opencvs_distortion_layouts_are_taken():
    """Issue 29: pybind11's TypeError for an Eigen parameter printed the whole array."""
    with pytest.raises(ValueError) as raised:
        g.backproject(np.zeros((4, 4), np.uint16), np.arange(16.0).reshape(4, 4))
    assert "[" not in str(raised.value) and "array(" not in str(raised.value)
    dist = [0.207966, -0.586138, 0.000722, 0.001048, 0.498570]
    pixels = np.array([[10.0, 20.0], [600.0, 400.0]])
    expected = g.PinholeCamera(K, dist).undistort_pixels(pixels)
    for layout in (np.array(dist), np.array(dist).reshape(1, 5), np.array(dist).reshape(5, 1), tuple(dist)):
        camera = g.PinholeCamera(K.tolist(), layout, 640, 480)  # cv2.calibrateCamera's (1, 5) too
        np.testing.assert_array_equal(camera.undistort_pixels(pixels), expected)
    np.testing.assert_array_equal(g.backproject(np.full((4, 4), 1000, np.uint16), K, dist=np.array(dist).reshape(1, 5)),
                                  g.backproject(np.full((4, 4), 1000, np.uint16), K, dist=dist))


def test_point_arrays_take_opencvs_layout_and_name_a_wrong_shape():
    """Issue 29: (N, 1, 3) / (N, 1, 2) where (N, 3) / (N, 2) is; a wrong shape named, not printed."""
    camera = g.PinholeCamera(K, [0.1, -0.05, 0.001, 0.0, 0.0], 640, 480)
    T = g.RigidTransform.from_axis_angle([0.1, 0.2, 0.0], [0.5, 0.0, 1.0])
    rng = np.random.default_rng(4)
    points = np.c_[rng.uniform(-0.5, 0.5, (6, 2)), rng.uniform(1, 3, 6)]
    pixels = camera.project(points)
    np.testing.assert_array_equal(camera.project(points.reshape(-1, 1, 3)), pixels)
    np.testing.assert_array_equal(camera.unproject(pixels.reshape(-1, 1, 2), points[:, 2]),
                                  camera.unproject(pixels, points[:, 2]))
    np.testing.assert_array_equal(camera.undistort_pixels(pixels.reshape(-1, 1, 2)), camera.undistort_pixels(pixels))
    np.testing.assert_array_equal(T.apply(points.reshape(-1, 1, 3)), T.apply(points))
    np.testing.assert_array_equal(T * points.reshape(-1, 1, 3), T * points)
    for call, message in [
        (lambda: camera.project(points[:, :2]), "points_in_cam: must have shape (N, 3) or (N, 1, 3), got (6, 2)"),
        (lambda: camera.unproject(points), "pixels: must have shape (N, 2) or (N, 1, 2), got (6, 3)"),
        (lambda: camera.undistort_pixels(pixels.ravel()), "pixels: must have shape (N, 2) or (N, 1, 2), got (12,)"),
        (lambda: T.apply(points.T), "points: must have shape (N, 3) or (N, 1, 3), got (3, 6)"),
        (lambda: T * points[:, :2], "points: must have shape (N, 3), (N, 1, 3) or (3,), got (6, 2)"),
    ]:
        with pytest.raises(ValueError) as raised:
            call()
        assert str(raised.value) == message
