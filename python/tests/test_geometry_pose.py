"""rigsense.geometry pose estimators against OpenCV (cv2.solvePnP / solvePnPRansac), closed-form
truth on synthetic data, and the real slambook2 RGB-D frames with their ground-truth poses."""
import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")
from conftest import data_path  # noqa: E402

from rigsense import geometry  # noqa: E402

K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])


def random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def problem(n, sigma=0.0, outliers=0.0, seed=0):
    """The standard protocol, generated here independently of the C++ generator."""
    rng = np.random.default_rng(seed)
    in_cam = np.c_[rng.uniform(-2, 2, (n, 2)), rng.uniform(4, 8, n)]
    R = random_rotation(rng)
    t = in_cam.mean(axis=0)
    world = (in_cam - t) @ R  # R^T (x - t), row-wise
    pixels = in_cam[:, :2] / in_cam[:, 2:] * 800 + [320, 240] + rng.normal(0, sigma, (n, 2)) if sigma else \
        in_cam[:, :2] / in_cam[:, 2:] * 800 + [320, 240]
    is_outlier = np.zeros(n, bool)
    k = int(round(outliers * n))
    idx = rng.permutation(n)[:k]
    is_outlier[idx] = True
    pixels[idx] = rng.uniform([0, 0], [640, 480], (k, 2))
    return world, pixels, R, t, is_outlier


def rotation_error_deg(R_est, R_true):
    return np.degrees(np.arccos(np.clip((np.trace(R_est.T @ R_true) - 1) / 2, -1, 1)))


def opencv(world, pixels, flags):
    ok, rvec, tvec = cv2.solvePnP(world, pixels, K, None, flags=flags)
    return cv2.Rodrigues(rvec)[0], tvec.ravel()


def test_epnp_exact_on_noise_free_data_and_pose_contract():
    for seed in range(10):
        world, pixels, R, t, _ = problem(12, seed=seed)
        pose = geometry.epnp(world, pixels, K)
        assert pose.R.shape == (3, 3) and pose.t.shape == (3,)
        np.testing.assert_allclose(pose.R, R, atol=1e-8)
        np.testing.assert_allclose(pose.t, t, atol=1e-8)
        assert isinstance(pose.cam_from_world, geometry.RigidTransform)
        np.testing.assert_allclose(pose.cam_from_world * world, world @ pose.R.T + pose.t, atol=1e-12)
        np.testing.assert_allclose(pose.world_from_cam.matrix, np.linalg.inv(pose.cam_from_world.matrix), atol=1e-9)


def test_epnp_planar_exact():
    rng = np.random.default_rng(3)
    world = np.c_[rng.uniform(-1, 1, (10, 2)), np.zeros(10)]
    R, _ = cv2.Rodrigues(np.array([0.3, -0.2, 0.1]))
    t = np.array([0.1, -0.2, 5.0])
    cam = world @ R.T + t
    pixels = cam[:, :2] / cam[:, 2:] * 800 + [320, 240]
    pose = geometry.epnp(world, pixels, K)
    np.testing.assert_allclose(pose.R, R, atol=1e-8)
    np.testing.assert_allclose(pose.t, t, atol=1e-8)


def test_epnp_matches_opencv_epnp_accuracy_under_noise():
    ours, peer = [], []
    for seed in range(200):
        world, pixels, R, t, _ = problem(20, sigma=2.0, seed=100 + seed)
        ours.append(rotation_error_deg(geometry.epnp(world, pixels, K).R, R))
        peer.append(rotation_error_deg(opencv(world, pixels, cv2.SOLVEPNP_EPNP)[0], R))
    assert np.median(ours) <= 1.05 * np.median(peer)


def test_epnp_with_opencvs_control_points_is_opencvs_epnp():
    """The control points' placement (each PCA axis's sign) is the only difference: one of the 8
    sign choices gives OpenCV's pose (docs/geometry-pose.md)."""
    for seed in range(10):
        world, pixels, R, t, _ = problem(100, sigma=5.0, seed=700 + seed)
        R_cv, t_cv = opencv(world, pixels, cv2.SOLVEPNP_EPNP)
        closest = min(rotation_error_deg(geometry.epnp(world, pixels, K, control_point_signs=s).R, R_cv)
                      for s in range(8))
        assert closest < 1e-4  # arccos of the trace resolves ~1e-6 deg; a different placement moves 0.05+ deg
    with pytest.raises(ValueError, match="control_point_signs"):
        geometry.epnp(world, pixels, K, control_point_signs=8)


def test_refinement_reaches_opencv_iterative():
    ours, peer = [], []
    for seed in range(150):
        world, pixels, R, t, _ = problem(20, sigma=2.0, seed=300 + seed)
        refined = geometry.refine_pose(geometry.epnp(world, pixels, K), world, pixels, K)
        assert refined.success
        ours.append(rotation_error_deg(refined.pose.R, R))
        peer.append(rotation_error_deg(opencv(world, pixels, cv2.SOLVEPNP_ITERATIVE)[0], R))
    assert np.median(ours) <= 1.02 * np.median(peer)


@pytest.mark.parametrize("n", [20, 100])
def test_robust_at_fifty_percent_outliers(n):
    good = 0
    for seed in range(100):
        world, pixels, R, t, is_outlier = problem(n, sigma=1.0, outliers=0.5, seed=seed)
        result = geometry.solve_pnp_robust(world, pixels, K, threshold_px=8.0, seed=seed)
        assert result.inlier_mask.shape == (n,) and result.inlier_mask.dtype == bool
        assert isinstance(result.iterations, int) and result.iterations > 0
        ok = (result.success and rotation_error_deg(result.pose.R, R) < 1.0
              and np.linalg.norm(result.pose.t - t) / np.linalg.norm(t) < 0.05)
        good += ok
        if ok:
            assert np.count_nonzero(is_outlier & ~result.inlier_mask) >= 0.8 * is_outlier.sum()
    assert good >= 99


def test_robust_options_and_seed():
    world, pixels, *_ = problem(40, sigma=1.0, outliers=0.3, seed=8)
    options = geometry.RobustPnPOptions()
    options.confidence = 0.999
    options.seed = 5
    a = geometry.solve_pnp_robust(world, pixels, K, options=options)
    b = geometry.solve_pnp_robust(world, pixels, K, options=options)
    assert a.success and a.iterations == b.iterations
    np.testing.assert_array_equal(a.inlier_mask, b.inlier_mask)
    options.confidence = 2.0
    with pytest.raises(ValueError, match="confidence"):
        geometry.solve_pnp_robust(world, pixels, K, options=options)


def test_robust_threshold_from_known_noise():
    # At 5 px noise the default 8 px threshold drops true inliers; the noise-derived 3.03 sigma keeps them.
    world, pixels, *_ = problem(40, sigma=5.0, outliers=0.0, seed=12)
    options = geometry.RobustPnPOptions()
    assert options.inlier_threshold() == options.threshold_px == 8.0
    fixed = geometry.solve_pnp_robust(world, pixels, K, options=options)
    options.noise_sigma_px = 5.0
    assert options.inlier_threshold() == pytest.approx(5.0 * np.sqrt(9.2103), abs=1e-3)  # chi2(2) 99 %
    known = geometry.solve_pnp_robust(world, pixels, K, options=options)
    assert known.success and known.num_inliers > fixed.num_inliers
    options.noise_sigma_px = -1.0
    with pytest.raises(ValueError, match="noise_sigma_px"):
        options.check()


def test_resampled_contract_and_documented_weakness():
    world, pixels, R, t, _ = problem(20, sigma=0.5, seed=4)
    clean = geometry.solve_pnp_resampled(world, pixels, K, threshold_px=8.0, seed=0)
    assert clean.success and clean.iterations == 1
    assert rotation_error_deg(clean.pose.R, R) < 0.5
    successes = 0
    for seed in range(30):
        world, pixels, R, t, _ = problem(20, sigma=1.0, outliers=0.5, seed=50 + seed)
        result = geometry.solve_pnp_resampled(world, pixels, K, threshold_px=8.0, seed=seed)
        assert result.inlier_mask.shape == (20,)
        successes += result.success and rotation_error_deg(result.pose.R, R) < 1.0
    assert successes <= 3  # the reports' mode cannot meet its own stop rule at 50 % outliers


def test_posit_against_opencv_iterative():
    model = np.array([[0, 0, 0], [0, -0.33, -0.065], [-0.225, 0.17, -0.135], [0.225, 0.17, -0.135],
                      [-0.15, -0.15, -0.125], [0.15, -0.15, -0.125]]) / 4
    R, _ = cv2.Rodrigues(np.array([np.pi + 0.2, 0.3, 0.05]))
    t = np.array([0.03, -0.02, 0.6])
    cam = model @ R.T + t
    pixels = cam[:, :2] / cam[:, 2:] * 800 + [320, 240]
    result = geometry.posit(model, pixels, K)
    assert result.success, result.message
    np.testing.assert_allclose(result.pose.R, R, atol=1e-6)
    np.testing.assert_allclose(result.pose.t, t, atol=1e-6)
    noisy = pixels + np.random.default_rng(1).normal(0, 1.0, pixels.shape)
    ours = geometry.refine_pose(geometry.posit(model, noisy, K).pose, model, noisy, K).pose
    # ITERATIVE started at the truth (unstarted, its DLT start flips on this small model): the
    # ML optimum that POSIT + refine_pose must reach.
    ok, rvec, tvec = cv2.solvePnP(model, noisy, K, None, cv2.Rodrigues(R)[0], t.reshape(3, 1).copy(),
                                  useExtrinsicGuess=True, flags=cv2.SOLVEPNP_ITERATIVE)
    assert rotation_error_deg(ours.R, cv2.Rodrigues(rvec)[0]) < 0.05
    flat = model.copy()
    flat[:, 2] = 0
    assert not geometry.posit(flat, pixels, K).success


def test_bad_input_raises_value_error_naming_the_argument():
    world, pixels, *_ = problem(10)
    with pytest.raises(ValueError, match="points_world"):
        geometry.epnp(world[:, :2], pixels, K)
    with pytest.raises(ValueError, match="pixels"):
        geometry.epnp(world, pixels[:5], K)
    with pytest.raises(ValueError, match="K"):
        geometry.epnp(world, pixels, np.eye(2))
    with pytest.raises(ValueError, match="points_world"):
        geometry.epnp(world[:3], pixels[:3], K)
    bad = world.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="points_world"):
        geometry.epnp(bad, pixels, K)
    with pytest.raises(ValueError, match="loss"):
        geometry.refine_pose(geometry.epnp(world, pixels, K), world, pixels, K, loss="l1")


def test_epnp_degenerate_configuration_is_success_false_not_an_exception():
    """CONVENTIONS' third tier (issue 29): collinear points are an expected miss."""
    world, pixels, R, t, _ = problem(10)
    result = geometry.epnp(np.outer(np.arange(10.0), [0.1, 0.2, 0.3]), pixels, K)
    assert isinstance(result, geometry.PoseResult)
    assert not result.success and not result
    assert "collinear" in result.message
    # Pose's accessors of a failed result raise with the message (no silent identity pose) ...
    with pytest.raises(ValueError, match="collinear"):
        result.R
    with pytest.raises(ValueError, match="^pose: success is False"):
        geometry.refine_pose(result, world, pixels, K)
    with pytest.raises(ValueError, match="pose: success is False"):
        geometry.Pose(result)
    # ... and those of a successful one are its pose's, so callers of the bare Pose keep working.
    good = geometry.epnp(world, pixels, K)
    assert good.success and good.message == "" and good.inlier_mask.all()
    for name in ("R", "t", "centre_in_world"):
        np.testing.assert_array_equal(getattr(good, name), getattr(good.pose, name))
    np.testing.assert_array_equal(good.cam_from_world.matrix, good.pose.cam_from_world.matrix)
    np.testing.assert_array_equal(good.world_from_cam.matrix, good.pose.world_from_cam.matrix)
    np.testing.assert_array_equal(geometry.Pose(good).R, good.pose.R)
    assert geometry.refine_pose(good, world, pixels, K).success
    with pytest.raises(ValueError, match="pose: must be a Pose or a PoseResult, got str"):
        geometry.refine_pose("identity", world, pixels, K)


def read_slambook_frame(index):
    root = data_path("rgbd/slambook2/ch5_rgbd")
    color = cv2.imread(str(root / "color" / f"{index}.png"), cv2.IMREAD_GRAYSCALE)
    depth = cv2.imread(str(root / "depth" / f"{index}.pgm"), cv2.IMREAD_UNCHANGED)
    poses = np.loadtxt(root / "pose.txt")
    tx, ty, tz, qx, qy, qz, qw = poses[index - 1]
    world_from_cam = geometry.RigidTransform.from_quaternion(np.array([qw, qx, qy, qz]), np.array([tx, ty, tz]))
    return color, depth, world_from_cam


def test_real_rgbd_frames_relative_pose_matches_ground_truth():
    """ORB matches between two real frames, 3-D from frame 1's depth, pixels in frame 2: the
    robust pose must agree with the dataset's ground-truth poses and with OpenCV USAC."""
    K_real = np.array([[518.0, 0, 325.5], [0, 519.0, 253.5], [0, 0, 1]])
    c1, d1, world_from_1 = read_slambook_frame(1)
    c2, _, world_from_2 = read_slambook_frame(2)
    orb = cv2.ORB_create(2000)
    k1, f1 = orb.detectAndCompute(c1, None)
    k2, f2 = orb.detectAndCompute(c2, None)
    matches = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True).match(f1, f2)
    points, pixels = [], []
    for m in matches:
        u, v = k1[m.queryIdx].pt
        z = d1[int(round(v)), int(round(u))] / 1000.0
        if z <= 0.1:
            continue
        points.append([(u - 325.5) * z / 518.0, (v - 253.5) * z / 519.0, z])
        pixels.append(k2[m.trainIdx].pt)
    points, pixels = np.array(points), np.array(pixels)
    assert len(points) > 50
    result = geometry.solve_pnp_robust(points, pixels, K_real, threshold_px=3.0, seed=0)
    assert result.success, result.message
    truth = world_from_2.inverse() * world_from_1  # cam2_from_cam1
    assert rotation_error_deg(result.pose.R, truth.R) < 2.0
    ok, rvec, tvec, inliers = cv2.solvePnPRansac(points, pixels, K_real, None, reprojectionError=3.0,
                                                 flags=cv2.USAC_DEFAULT)
    assert ok
    # Measured: ours 0.65 deg from the ground truth, OpenCV USAC 1.85 deg (threshold 3 px).
    assert rotation_error_deg(result.pose.R, truth.R) <= rotation_error_deg(cv2.Rodrigues(rvec)[0], truth.R) + 0.25


def test_calibrate_rig_rebuilds_table_5_1(tmp_path):
    """Report 001 Table 5.1 (P = R P' + t: kinect_from_cam, mm) from pairs synthesised from it."""
    table = [(np.array([[-0.98808, 0.08217, 0.13015], [-0.01150, -0.88261, 0.46996], [0.15349, 0.46287, 0.87304]]),
              np.array([-23.4745, -139.0706, 36.2407])),
             (np.array([[-0.94568, 0.24830, 0.20983], [0.01914, -0.60182, 0.79841], [0.32452, 0.75906, 0.56438]]),
              np.array([-265.7251, -640.1735, 251.9052]))]
    truth = []
    for R, t in table:
        U, _, Vt = np.linalg.svd(R)
        truth.append((U @ np.diag([1, 1, np.sign(np.linalg.det(U @ Vt))]) @ Vt, t / 1000))
    ident = {"R": np.eye(3).tolist(), "t": [0, 0, 0]}
    cam = {"width": 1280, "height": 960, "fx": 1000, "fy": 1000, "cx": 639.5, "cy": 479.5}
    rig_text = {"version": 1, "world_frame": "kinect0", "sensors": [
        {"id": "kinect0", "kind": "kinect_v1", "world_from_sensor": ident, "depth_scale": 1000,
         "intrinsics": {"width": 640, "height": 480, "fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5}}] +
        [{"id": f"camera{c}", "kind": "camera", "intrinsics": cam, "world_from_sensor": ident} for c in range(2)]}
    import json
    rig = geometry.parse_rig(json.dumps(rig_text))
    u, v = np.meshgrid(np.arange(640), np.arange(480))
    depth = (1.6 + 0.25 * np.sin(u / 90) * np.cos(v / 70)).astype(np.float32)
    rng = np.random.default_rng(0)
    rows = []
    for c, (R, t) in enumerate(truth):
        made = 0
        while made < 20:
            ku, kv = int(rng.integers(0, 640)), int(rng.integers(0, 480))
            z = float(depth[kv, ku])
            p = R.T @ (np.array([(ku - 319.5) * z / 525, (kv - 239.5) * z / 525, z]) - t)
            cu, cv_ = 1000 * p[0] / p[2] + 639.5, 1000 * p[1] / p[2] + 479.5
            if p[2] > 0 and 0 <= cu < 1280 and 0 <= cv_ < 960:
                rows.append((f"camera{c}", cu, cv_, ku, kv))
                made += 1
    rows[0] = ("camera0", 5.0, 5.0, rows[0][3], rows[0][4])  # one wrong mark
    new_rig, cameras, report = geometry.calibrate_rig(rig, depth, rows, depth_window_px=0)
    for c, (R, t) in enumerate(truth):
        entry = cameras[c]
        assert entry["success"], entry["message"]
        np.testing.assert_allclose(entry["kinect_from_cam"].R, R, atol=1e-6)
        np.testing.assert_allclose(entry["kinect_from_cam"].t, t, atol=1e-6)
        np.testing.assert_allclose(new_rig.sensor(f"camera{c}").world_from_sensor.t, t, atol=1e-6)
    assert not cameras[0]["inlier_mask"][0] and cameras[0]["inlier_mask"][1:].all()
    assert report.count("\n") == 41
    path = tmp_path / "pairs.csv"
    path.write_text("camera_id,camera_u,camera_v,kinect_u,kinect_v\n" +
                    "\n".join(",".join(str(x) for x in r) for r in rows))
    _, from_file, _ = geometry.calibrate_rig(rig, depth, str(path), depth_window_px=0)
    np.testing.assert_allclose(from_file[1]["kinect_from_cam"].t, truth[1][1], atol=1e-6)
    with pytest.raises(ValueError, match="method"):
        geometry.calibrate_rig(rig, depth, rows, method="magic")


def distorted_problem(n, dist, seed=0):
    """Pixels of a real (distorted) camera, from cv2.projectPoints (the independent model)."""
    world, _, R, t, _ = problem(n, seed=seed)
    pixels, _ = cv2.projectPoints(world, cv2.Rodrigues(R)[0], t, K, np.asarray(dist, float))
    return world, pixels.reshape(-1, 2), R, t


def test_opencv_shapes_give_the_same_poses():
    """(N, 1, 3) / (N, 1, 2), what cv2 hands out (projectPoints, goodFeaturesToTrack), as (N, 3) / (N, 2)."""
    world, pixels, R, t, _ = problem(30, sigma=1.0, outliers=0.2, seed=11)
    w3, p3 = world.reshape(-1, 1, 3), pixels.reshape(-1, 1, 2)
    np.testing.assert_array_equal(geometry.epnp(w3, p3, K).R, geometry.epnp(world, pixels, K).R)
    np.testing.assert_array_equal(geometry.solve_pnp_robust(w3, p3, K, seed=1).inlier_mask,
                                  geometry.solve_pnp_robust(world, pixels, K, seed=1).inlier_mask)
    np.testing.assert_array_equal(geometry.solve_pnp_resampled(w3, p3, K).pose.R,
                                  geometry.solve_pnp_resampled(world, pixels, K).pose.R)
    start = geometry.epnp(world, pixels, K)
    np.testing.assert_array_equal(geometry.refine_pose(start, w3, p3, K).pose.R,
                                  geometry.refine_pose(start, world, pixels, K).pose.R)
    np.testing.assert_array_equal(geometry.posit(w3, p3, K).pose.R, geometry.posit(world, pixels, K).pose.R)
    # float32 and lists convert, as before
    np.testing.assert_allclose(geometry.epnp(w3.astype(np.float32), p3.astype(np.float32).tolist(), K).R,
                               geometry.epnp(world, pixels, K).R, atol=1e-4)


@pytest.mark.parametrize("dist", [
    [-0.25, 0.08, 0.001, -0.0005],                                 # OpenCV's 4
    [-0.25, 0.08, 0.001, -0.0005, -0.01],                          # 5
    [0.3, -0.1, 0.001, -0.0005, 0.02, 0.55, -0.05, 0.05],          # 8 (rational)
])
def test_distortion_coefficients_undistort_before_solving(dist):
    world, pixels, R, t = distorted_problem(20, dist, seed=5)
    for layout in (np.array(dist), np.array(dist).reshape(1, -1), np.array(dist).reshape(-1, 1), list(dist)):
        pose = geometry.epnp(world, pixels, K, dist_coeffs=layout)
        assert pose.success
        np.testing.assert_allclose(pose.R, R, atol=1e-7)
        np.testing.assert_allclose(pose.t, t, atol=1e-7)
    assert rotation_error_deg(geometry.epnp(world, pixels, K).R, R) > 0.01  # without them: off
    robust = geometry.solve_pnp_robust(world.reshape(-1, 1, 3), pixels.reshape(-1, 1, 2), K, dist_coeffs=dist)
    assert robust.success and robust.num_inliers == 20 and robust.rms_inlier_error_px < 1e-6
    np.testing.assert_allclose(robust.pose.R, R, atol=1e-7)
    refined = geometry.refine_pose(geometry.epnp(world, pixels, K, dist_coeffs=dist), world, pixels, K,
                                   dist_coeffs=dist)
    np.testing.assert_allclose(refined.pose.t, t, atol=1e-7)
    assert geometry.solve_pnp_resampled(world, pixels, K, dist_coeffs=dist).success
    assert geometry.posit(world, pixels, K, dist_coeffs=dist).success
    # cv2.solvePnP with the same coefficients: the same pose
    ok, rvec, tvec = cv2.solvePnP(world, pixels, K, np.array(dist), flags=cv2.SOLVEPNP_EPNP)
    np.testing.assert_allclose(pose.t, tvec.ravel(), atol=1e-5)
    # all zeros is no distortion
    np.testing.assert_array_equal(geometry.epnp(world, pixels, K, dist_coeffs=np.zeros(5)).R,
                                  geometry.epnp(world, pixels, K).R)


def test_wrong_shapes_name_the_argument_the_expected_and_the_received_shape():
    world, pixels, *_ = problem(10)

    def message(call):
        with pytest.raises(ValueError) as raised:
            call()
        text = str(raised.value)
        assert "array(" not in text and "[[" not in text and len(text) < 200, text  # never the array
        return text

    assert message(lambda: geometry.epnp(world[:, :2], pixels, K)) == \
        "points_world: must have shape (N, 3) or (N, 1, 3), got (10, 2)"
    assert message(lambda: geometry.epnp(world, pixels.reshape(10, 2, 1), K)) == \
        "pixels: must have shape (N, 2) or (N, 1, 2), got (10, 2, 1)"
    assert message(lambda: geometry.solve_pnp_robust(world, pixels.ravel(), K)) == \
        "pixels: must have shape (N, 2) or (N, 1, 2), got (20,)"
    assert message(lambda: geometry.epnp(world, pixels, np.eye(4))) == \
        "K: must be a (3, 3) camera matrix, got (4, 4)"
    assert message(lambda: geometry.refine_pose(geometry.epnp(world, pixels, K), world, pixels, "K")) == \
        "K: must be a (3, 3) camera matrix, got str"
    assert message(lambda: geometry.posit(world, pixels, K.ravel())) == \
        "K: must be a (3, 3) camera matrix, got (9,)"
    assert message(lambda: geometry.epnp(world, pixels, K, dist_coeffs=np.zeros(14))).startswith(
        "dist_coeffs: must be OpenCV's 4, 5 or 8 distortion coefficients")
    assert message(lambda: geometry.epnp(world, pixels, K, dist_coeffs=np.zeros((2, 4)))).endswith("got (2, 4)")
    assert "dist_coeffs" in message(lambda: geometry.epnp(world, pixels, K, dist_coeffs=[np.nan, 0, 0, 0]))
    assert message(lambda: geometry.p3p(world[:4], world[:3])) == \
        "points_world: must have shape (3, 3) or (3, 1, 3), got (4, 3)"
    assert message(lambda: geometry.p3p(world[:3], np.eye(2))) == \
        "bearings: must have shape (3, 3) or (3, 1, 3), got (2, 2)"


def test_pose_results_pickle():
    import pickle
    world, pixels, *_ = problem(30, sigma=1.0, outliers=0.2, seed=2)
    result = geometry.solve_pnp_robust(world, pixels, K, seed=3)
    back = pickle.loads(pickle.dumps(result))
    assert isinstance(back, geometry.PoseResult) and back.success == result.success
    for name in ("inlier_mask", "reprojection_errors_px", "R", "t"):
        np.testing.assert_array_equal(getattr(back, name), getattr(result, name))
    assert (back.num_inliers, back.iterations, back.rms_inlier_error_px, back.message) == \
        (result.num_inliers, result.iterations, result.rms_inlier_error_px, result.message)
    failed = pickle.loads(pickle.dumps(geometry.epnp(np.outer(np.arange(10.0), [0.1, 0.2, 0.3]), pixels[:10], K)))
    assert not failed.success and "collinear" in failed.message
    pose = pickle.loads(pickle.dumps(result.pose))
    np.testing.assert_array_equal(pose.cam_from_world.matrix, result.pose.cam_from_world.matrix)
