"""The acceptance contract: is_waving and posture on UTKinect-Action3D, and bad input."""
import csv

import numpy as np
import pytest

from conftest import data_path
import rigsense.body as body

# A subset keeps the default run short; scripts/eval-body runs all 20 episodes.
EPISODES = [(2, 1), (4, 2), (5, 2), (8, 1), (10, 2)]


def _segments():
    path = data_path("skeleton/UTKinect-Action3D/segments.csv")
    with open(path) as f:
        return list(csv.DictReader(f))


def _episode(subject, episode):
    return body.load_utkinect(str(data_path(f"skeleton/UTKinect-Action3D/joints/joints_s{subject:02d}_e{episode:02d}.txt")))


def test_waving_is_found_in_wave_hands_segments_only():
    segments = _segments()
    tp = fp = fn = 0
    for subject, episode in EPISODES:
        seq = _episode(subject, episode)
        waving = body.is_waving(seq["joints"], joint_set="kinect_v1", fps=15.0)
        assert waving.shape == (seq["joints"].shape[0],) and waving.dtype == bool
        for s in segments:
            if (int(s["subject"]), int(s["episode"])) != (subject, episode) or s["start_frame"] == "NaN":
                continue
            inside = (seq["frame_numbers"] >= float(s["start_frame"])) & (seq["frame_numbers"] <= float(s["end_frame"]))
            if not inside.any():
                continue
            detected = waving[inside].mean() >= 0.5
            truth = s["action"] == "waveHands"
            tp += detected and truth
            fp += detected and not truth
            fn += truth and not detected
    precision = tp / max(1, tp + fp)
    recall = tp / max(1, tp + fn)
    f1 = 2 * precision * recall / max(1e-12, precision + recall)
    assert f1 >= 0.9, (precision, recall)


def test_sitting_after_sit_down_and_standing_after_stand_up():
    segments = _segments()
    correct = labelled = 0
    for subject, episode in EPISODES:
        seq = _episode(subject, episode)
        labels = body.posture(seq["joints"], joint_set="kinect_v1")
        assert labels.shape == (seq["joints"].shape[0],)
        assert set(np.unique(labels)) <= {"sitting", "standing", "unknown"}
        mine = {s["action"]: s for s in segments if (int(s["subject"]), int(s["episode"])) == (subject, episode)}
        f = seq["frame_numbers"]
        sitting = (f >= float(mine["sitDown"]["end_frame"])) & (f <= float(mine["standUp"]["start_frame"]))
        standing = (f >= float(mine["standUp"]["end_frame"])) & (f < float(mine["pickUp"]["start_frame"]))
        correct += np.sum(labels[sitting] == "sitting") + np.sum(labels[standing] == "standing")
        labelled += sitting.sum() + standing.sum()
    assert labelled > 50
    assert correct / labelled >= 0.95, (correct, labelled)


def test_posture_with_a_given_floor_and_upper_body_only():
    seq = _episode(4, 2)
    feet = seq["joints"][:, [15, 19], 1]
    floor_y = float(np.nanpercentile(feet, 10))
    with_floor = body.posture(seq["joints"], floor_y=floor_y)
    fitted = body.posture(seq["joints"])
    assert np.mean(with_floor == fitted) > 0.9
    upper = body.convert_joints(seq["joints"], "kinect_v1", "upper_body")
    assert upper.shape == (seq["joints"].shape[0], 10, 3)
    labels = body.posture(upper, joint_set="upper_body", floor_y=floor_y)
    assert set(np.unique(labels)) <= {"sitting", "standing", "unknown"}


def _synthetic_wave(frames=90, fps=15.0):
    """A person facing the sensor whose right hand waves side to side above the shoulder."""
    joints = np.zeros((frames, 20, 3))
    joints[:] = np.array([0.0, 1.0, 2.5])
    joints[:, 2] = [0, 1.4, 2.5]      # ShoulderCenter
    joints[:, 3] = [0, 1.65, 2.5]     # Head
    joints[:, 4] = [-0.2, 1.4, 2.5]   # ShoulderLeft
    joints[:, 8] = [0.2, 1.4, 2.5]    # ShoulderRight
    joints[:, 7] = [-0.25, 0.8, 2.5]  # HandLeft, lowered
    t = np.arange(frames) / fps
    joints[:, 11] = np.c_[0.2 + 0.25 * np.sin(2 * np.pi * t), np.full(frames, 1.7), np.full(frames, 2.5)]
    return joints


def test_waving_contract_on_synthetic_strokes_and_nan_joints():
    joints = _synthetic_wave()
    assert body.is_waving(joints).mean() > 0.85
    joints[::7, 11] = np.nan  # dropped hand joints are skipped, not invented
    assert body.is_waving(joints).mean() > 0.8
    lowered = _synthetic_wave()
    lowered[:, 11, 1] = 1.0  # hand below the shoulder: clapping height
    assert not body.is_waving(lowered).any()
    assert body.is_waving(np.zeros((0, 20, 3))).shape == (0,)


@pytest.mark.parametrize("call", [
    lambda j: body.is_waving(j, joint_set="kinect_v3"),
    lambda j: body.is_waving(j[:, :19]),
    lambda j: body.is_waving(j[0]),
    lambda j: body.is_waving(j, fps=0),
    lambda j: body.is_waving(j, fps=float("nan")),
    lambda j: body.posture(j, joint_set="nope"),
    lambda j: body.posture(j, floor_y=float("inf")),
    lambda j: body.posture(j[..., :2]),
])
def test_bad_input_raises_value_error_naming_the_argument(call):
    with pytest.raises(ValueError) as error:
        call(_synthetic_wave())
    assert any(word in str(error.value) for word in ("joint_set", "joints", "fps", "floor_y"))


def test_options_reject_unknown_keys_and_bad_values():
    with pytest.raises(ValueError, match="amplitde_m"):
        body.WaveOptions(amplitde_m=0.2)
    with pytest.raises(ValueError, match="max_leg_s"):
        body.WaveOptions(max_leg_s=-1)
    assert body.WaveOptions(min_legs=4).min_legs == 4


def test_the_other_joint_sets_give_the_same_answers():
    seq = _episode(4, 2)
    v2 = body.convert_joints(seq["joints"], "kinect_v1", "kinect_v2")
    upper = body.convert_joints(seq["joints"], "kinect_v1", "upper_body")
    assert np.array_equal(body.posture(v2, joint_set="kinect_v2"), body.posture(seq["joints"]))
    waving = body.is_waving(seq["joints"])
    assert np.array_equal(body.is_waving(v2, joint_set="kinect_v2"), waving)
    assert np.array_equal(body.is_waving(upper, joint_set="upper_body"), waving)


def test_frames_without_joints_are_unknown_not_guessed():
    lost = np.full((30, 20, 3), np.nan)
    assert np.all(body.posture(lost) == "unknown")
    assert not body.is_waving(lost).any()
    assert body.posture(np.zeros((0, 20, 3))).shape == (0,)
