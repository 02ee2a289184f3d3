"""Arm angles against a numpy statement of their definition; streaming detectors; conversions."""
import numpy as np
import pytest

from conftest import data_path
import rigsense.body as body


def _numpy_arm_angles(joints):
    """docs/body.md: u = elbow - shoulder in the body frame; elevation asin(u_y/|u|); azimuth atan2(u.out, u_z)."""
    up = np.array([0.0, 1.0, 0.0])
    across = joints[:, 8] - joints[:, 4]
    lateral = across - (across @ up)[:, None] * up
    lateral /= np.linalg.norm(lateral, axis=1, keepdims=True)
    forward = np.cross(up, lateral)
    out = []
    for shoulder, elbow, sign in ((4, 5, -1.0), (8, 9, 1.0)):
        u = joints[:, elbow] - joints[:, shoulder]
        x, y, z = (u * lateral).sum(1), u @ up, (u * forward).sum(1)
        out += [np.degrees(np.arcsin(y / np.linalg.norm(u, axis=1))), np.degrees(np.arctan2(sign * x, z))]
    return np.stack(out, axis=1)


def test_arm_angles_match_their_definition_on_real_skeletons():
    seq = body.load_utkinect(str(data_path("skeleton/UTKinect-Action3D/joints/joints_s03_e01.txt")))
    angles = body.arm_angles(seq["joints"], "kinect_v1")
    assert angles.shape == (len(seq["joints"]), 4)
    np.testing.assert_allclose(angles, _numpy_arm_angles(seq["joints"]), atol=1e-9)
    single = body.arm_angles(seq["joints"][0], "kinect_v1")
    np.testing.assert_allclose(single, angles[0])
    missing = seq["joints"][:3].copy()
    missing[:, 5] = np.nan  # left elbow lost
    assert np.all(np.isnan(body.arm_angles(missing)[:, :2]))


def test_streaming_detectors_agree_with_the_sequence_versions():
    seq = body.load_utkinect(str(data_path("skeleton/UTKinect-Action3D/joints/joints_s06_e01.txt")))
    joints, times = seq["joints"], np.arange(len(seq["joints"])) / 15.0
    wave = body.WaveDetector("kinect_v1")
    streamed = np.array([wave.push(j, t) for j, t in zip(joints, times)])
    offline = body.is_waving(joints)
    # The causal detector starts late (it needs three strokes) and ends late (it holds for up to
    # max_leg_s = 1.5 s = 23 rows after the last turning point); elsewhere it must agree.
    extra = np.flatnonzero(streamed & ~offline)
    assert all(offline[max(0, i - 23):i].any() for i in extra)
    assert np.sum(streamed & offline) >= 0.5 * np.sum(offline)
    classifier = body.PostureClassifier("kinect_v1")
    live = np.array([classifier.push(j, t) for j, t in zip(joints, times)])
    assert np.mean(live == body.posture(joints)) > 0.9
    assert classifier.push(joints[0], -1.0) == classifier.posture  # clock backwards: skipped
    assert classifier.out_of_order_frames == 1
    with pytest.raises(ValueError, match="timestamp_s"):
        wave.push(joints[0], float("nan"))


def test_conversion_relative_positions_and_hands():
    seq = body.load_utkinect(str(data_path("skeleton/UTKinect-Action3D/joints/joints_s01_e02.txt")))
    j = seq["joints"][:10]
    v2 = body.convert_joints(j, "kinect_v1", "kinect_v2")
    names_v1, names_v2 = body.joint_names("kinect_v1"), body.joint_names("kinect_v2")
    np.testing.assert_array_equal(v2[:, names_v2.index("HandRight")], j[:, names_v1.index("HandRight")])
    np.testing.assert_array_equal(v2[:, names_v2.index("SpineShoulder")], j[:, names_v1.index("ShoulderCenter")])
    rel = body.relative_positions(j[0], "kinect_v1")
    assert rel.shape == (190, 3)
    # Rotating the body about the vertical and scaling it leaves the feature unchanged.
    c, s = np.cos(1.1), np.sin(1.1)
    moved = 1.4 * j[0] @ np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]]) + [2.0, 0.3, -1.0]
    np.testing.assert_allclose(body.relative_positions(moved, "kinect_v1"), rel, atol=1e-9)
    hands = body.hand_trajectories(seq["joints"])
    np.testing.assert_array_equal(hands["left"], seq["joints"][:, names_v1.index("HandLeft")])
    centre = body.body_centre(j)
    np.testing.assert_allclose(centre, j[:, [0, 1, 2]].mean(axis=1), atol=1e-12)
