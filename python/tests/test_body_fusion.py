"""Fusion from Python: a UTKinect episode split into two synthetic sensors (numpy is the oracle)."""
import numpy as np
import pytest

from conftest import data_path
import rigsense
import rigsense.body as body
from rigsense import _geometry


def _rotation_y(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _observe(world, world_from_sensor, sigma, rng, drop=0.15):
    """world (T, J, 3) -> the sensor's (T, J, 3) with noise and dropped joints (NaN)."""
    R, t = world_from_sensor[:3, :3], world_from_sensor[:3, 3]
    local = (world - t) @ R  # sensor_from_world: R^T (x - t)
    local = local + rng.normal(0, sigma, local.shape)
    local[rng.random(local.shape[:2]) < drop] = np.nan
    return local


def _to_world(local, world_from_sensor):
    return local @ world_from_sensor[:3, :3].T + world_from_sensor[:3, 3]


def _rms(estimate, truth):
    error = np.linalg.norm(estimate - truth, axis=-1)
    return float(np.sqrt(np.nanmean(error ** 2))), int(np.sum(np.isfinite(error)))


def test_two_sensors_at_different_rates_beat_either_alone():
    seq = body.load_utkinect(str(data_path("skeleton/UTKinect-Action3D/joints/joints_s05_e01.txt")))
    world, times = seq["joints"], seq["timestamps_s"]
    rng = np.random.default_rng(9)
    a = np.eye(4); a[:3, :3] = _rotation_y(0.4); a[:3, 3] = [1.2, 0.0, -0.4]
    b = np.eye(4); b[:3, :3] = _rotation_y(-0.7); b[:3, 3] = [-1.6, 0.1, 0.5]
    seen_a = _observe(world, a, 0.03, rng)
    every_other = np.arange(0, len(times), 2)
    seen_b = _observe(world[every_other], b, 0.03, rng)
    options = body.FusionOptions(max_interpolation_gap_s=0.6, max_time_offset_s=0.01)
    fused = body.fuse_streams(
        [{"joints": seen_a, "timestamps_s": times}, {"joints": seen_b, "timestamps_s": times[every_other]}],
        [a, _geometry.RigidTransform.from_matrix(b)], times, joint_set="kinect_v1", options=options)
    rms_fused, n_fused = _rms(fused["joints"], world)
    rms_a, n_a = _rms(_to_world(seen_a, a), world)
    rms_b, _ = _rms(_to_world(seen_b, b), world[every_other])
    assert rms_fused < rms_a and rms_fused < rms_b, (rms_fused, rms_a, rms_b)
    assert n_fused > n_a  # b fills joints a dropped
    assert np.all(fused["persons"] == 1)
    both = fused["used_sensors"] == 3
    assert both.mean() > 0.5


def test_one_instant_rejects_a_disagreeing_joint_and_reports_provenance():
    joints = np.zeros((10, 3)); joints[:, 1] = np.linspace(0.8, 1.7, 10); joints[:, 2] = 2.0
    far = joints.copy(); far[5] += [0.0, 0.0, 0.6]
    near = joints + 0.01
    persons = body.fuse([joints, near, far], [np.eye(4)] * 3, joint_set="upper_body")
    assert len(persons) == 1
    p = persons[0]
    assert p["rejected_sensors"][5] == 0b100
    assert p["used_sensors"][5] == 0b011
    np.testing.assert_allclose(p["joints"][5], (joints[5] + near[5]) / 2, atol=1e-12)
    assert p["rejected_joints"] == 1


def test_bad_input_is_rejected_or_counted():
    joints = np.zeros((2, 10, 3))
    with pytest.raises(ValueError, match="bodies"):
        body.fuse([joints], [np.eye(4), np.eye(4)], joint_set="upper_body")
    with pytest.raises(ValueError, match="world_from_sensor"):
        body.fuse([joints], [np.ones((4, 4))], joint_set="upper_body")
    with pytest.raises(ValueError, match="joint_set"):
        body.fuse([joints], [np.eye(4)], joint_set="kinect_v9")
    # A clock going backwards: the frame is dropped and counted.
    times = np.array([0.0, 0.1, 0.05, 0.2])
    stream = {"joints": np.zeros((4, 10, 3)) + [0, 1, 2], "timestamps_s": times}
    out = body.fuse_streams([stream], [np.eye(4)], [0.0, 0.1, 0.2], joint_set="upper_body")
    assert out["out_of_order_dropped"] == [1]
    with pytest.raises(ValueError, match="times_s"):
        body.fuse_streams([stream], [np.eye(4)], [0.0, np.nan], joint_set="upper_body")
