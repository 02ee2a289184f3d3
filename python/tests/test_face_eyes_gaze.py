"""rigsense.face gaze angles (eq 3-4), calibration, gaze ray, plane hit and mutual gaze (F1),
against closed forms written in numpy."""
import math

import numpy as np
import pytest

from rigsense import face


def test_gaze_angles_eq_3_4():
    theta, phi = face.gaze_angles((106, 52), (80, 50), (120, 50), gamma=2.5, epsilon=3.0)
    assert theta == pytest.approx(math.atan(2.5 * 6 / 40))
    assert phi == pytest.approx(math.atan(3.0 * 2 / 40))
    u, v = face.pupil_displacement((106, 52), (80, 50), (120, 50))
    assert (u, v) == pytest.approx((6 / 40, 2 / 40))
    with pytest.raises(ValueError, match="corner_b_xy"):
        face.gaze_angles((1, 1), (5, 5), (5, 5))


def test_calibration_recovers_parameters():
    rng = np.random.default_rng(1)
    d = rng.uniform(-0.2, 0.2, (12, 2))
    truth = np.column_stack([np.arctan(2.2 * d[:, 0]), np.arctan(2.9 * d[:, 1])])
    fit = face.calibrate_gaze(d, truth)
    assert fit["success"]
    assert fit["gamma"] == pytest.approx(2.2) and fit["epsilon"] == pytest.approx(2.9)
    assert fit["message"] == ""


def test_offset_calibration_where_the_gains_are_not_constrained():
    # The eyes barely move; the truth is an offset plus a noise that turns against the pupil
    # (a head-pose error): the fitted gain is <= 0, the offset alone is well defined.
    rng = np.random.default_rng(3)
    d = rng.normal(0, 0.01, (200, 2))
    truth = np.column_stack([np.arctan(2 * d[:, 0] + math.tan(math.radians(-3))) - 6 * d[:, 0],
                             np.arctan(2 * d[:, 1] + math.tan(math.radians(8)))])
    truth += rng.normal(0, math.radians(4), truth.shape)
    failed = face.calibrate_gaze(d, truth, fit_biases=True)
    assert not failed["success"] and "fit_gains = false" in failed["message"]
    fit = face.calibrate_gaze(d, truth, fit_biases=True, fit_gains=False, gamma=2.0, epsilon=2.0)
    assert fit["success"] and (fit["gamma"], fit["epsilon"]) == (2.0, 2.0)
    # The oracle: the mean residual of the tangents at the fixed gain.
    assert fit["theta_bias"] == pytest.approx(np.mean(np.tan(truth[:, 0]) - 2 * d[:, 0]))
    assert fit["phi_bias"] == pytest.approx(np.mean(np.tan(truth[:, 1]) - 2 * d[:, 1]))
    assert math.degrees(math.atan(fit["phi_bias"])) == pytest.approx(8, abs=1.5)
    with pytest.raises(ValueError, match="fit_gains"):
        face.calibrate_gaze(d, truth, fit_biases=False, fit_gains=False)


def test_gaze_direction_and_ray():
    d = face.gaze_direction((0.0, 0.0))
    assert np.allclose(d, [0, 0, 1])
    R = np.array([[-1.0, 0, 0], [0, 1, 0], [0, 0, -1]])  # a face looking into the camera
    d = face.gaze_direction((math.radians(10), 0.0), R)
    assert d[0] > 0.1 and d[2] < -0.9
    K = np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]])
    T = np.eye(4)
    T[:3, 3] = [1, 2, 3]
    origin, direction = face.gaze_ray(K, (370.0, 190.0), 1.5, T, None, (0.0, 0.0))
    assert np.allclose(origin, [1 + 1.5 * 50 / 500, 2 - 1.5 * 50 / 500, 3 + 1.5])
    assert np.allclose(direction, [0, 0, 1])
    assert face.gaze_ray(K, (370.0, 190.0), 0.0) is None
    with pytest.raises(ValueError, match=r"^K: must be a \(3, 3\) camera matrix, got \(2, 2\)$"):
        face.gaze_ray(np.eye(2), (370.0, 190.0), 1.5)


def test_plane_hit_closed_form():
    table = np.array([[0, 0, 0.7], [1, 0, 0.7], [0, 1, 0.7]])
    down = math.radians(30)
    hit = face.intersect_plane((0, 0, 1.2), (math.cos(down), 0, -math.sin(down)), table)
    assert np.allclose(hit, [0.5 / math.tan(down), 0, 0.7])
    assert face.intersect_plane((0, 0, 1.2), (1, 0, 0), table) is None


def test_mutual_gaze_away_from_the_boundary():
    rng = np.random.default_rng(7)
    correct = total = 0
    for _ in range(500):
        origin = rng.uniform(-1, 1, 3)
        robot = rng.uniform(-1, 1, 3) + [0, 0, 3]
        to_robot = (robot - origin) / np.linalg.norm(robot - origin)
        angle = rng.uniform(0, 40)
        if abs(angle - 10) < 1:
            continue
        side = np.cross(to_robot, rng.normal(size=3))
        side /= np.linalg.norm(side)
        a = math.radians(angle)
        direction = math.cos(a) * to_robot + math.sin(a) * side
        assert face.angle_to_target_deg(origin, direction, robot) == pytest.approx(angle, abs=1e-6)
        total += 1
        correct += face.mutual_gaze(origin, direction, robot, 10.0) == (angle < 10)
    assert correct / total >= 0.95


def test_mutual_gaze_tracker_hysteresis():
    tracker = face.MutualGazeTracker(enter_tolerance_deg=8, exit_tolerance_deg=12, frames_to_switch=1)
    robot = (0.0, 0.0, 2.0)

    def at(deg):
        a = math.radians(deg)
        return (0.0, 0.0, 0.0), (math.sin(a), 0.0, math.cos(a))

    assert tracker.update(*at(5), robot)
    assert tracker.update(*at(11), robot)  # inside the band: stays on
    assert not tracker.update(*at(13), robot)
    assert not tracker.update(*at(11), robot)
    assert not tracker.update(None, None, robot)
    with pytest.raises(ValueError, match="exit_tolerance_deg"):
        face.MutualGazeTracker(enter_tolerance_deg=10, exit_tolerance_deg=5)
