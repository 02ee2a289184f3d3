"""rigsense.sim.gestures (generated arm gestures per subject) and the waving detector on held-out
generated subjects: the new rule beats the original one and the naive hand-above-shoulder rule."""
import numpy as np
import pytest

import rigsense.body as body
from rigsense import eval_waving as ev
from rigsense.sim import gestures


def test_sequences_have_kinect_v1_shapes_and_labels():
    data = gestures.make_dataset(seed=5, subjects=2)
    assert len(data) == 2 * len(gestures.ACTIONS)
    assert tuple(body.joint_names("kinect_v1")) == gestures.JOINTS
    for seq in data:
        t = len(seq["timestamps_s"])
        assert seq["joints"].shape == (t, 20, 3) and seq["gesture"].shape == (t,)
        assert seq["gesture"].dtype == bool and 0.2 < seq["gesture"].mean() < 0.9
        assert np.all(np.diff(seq["timestamps_s"]) > 0)
        assert seq["fps"] in (15.0, 30.0) and seq["positive"] == (seq["action"] in gestures.POSITIVES)
        assert 0 < np.mean(np.isnan(seq["joints"][..., 0])) < 0.05  # dropouts, but few
    # Heights from a child to a tall adult: the head above the feet.
    heights = [np.nanmedian(s["joints"][:, 3, 1] - s["joints"][:, 15, 1]) for s in data]
    assert min(heights) > 0.9 and max(heights) < 1.9


def test_same_seed_same_sequences_other_seed_other_people():
    a, b = gestures.make_dataset(seed=3, subjects=1), gestures.make_dataset(seed=3, subjects=1)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x["joints"], y["joints"])
        np.testing.assert_array_equal(x["timestamps_s"], y["timestamps_s"])
    c = gestures.make_dataset(seed=4, subjects=1)
    assert not np.array_equal(np.nan_to_num(a[0]["joints"][:10]), np.nan_to_num(c[0]["joints"][:10]))
    with pytest.raises(ValueError, match="action"):
        gestures.perform("juggle", gestures.draw_subject(np.random.default_rng(0), 0), np.random.default_rng(0))


def test_waving_on_held_out_generated_subjects():
    # Seed 2, subjects 100-109: not the subjects the defaults were chosen on (seed 1, 0-9).
    data = gestures.make_dataset(seed=2, subjects=10, first_subject=100)
    new = ev.score_generated(data, ev.detector(body.WaveOptions()))
    old = ev.score_generated(data, ev.detector(body.WaveOptions.zigzag_only()))
    naive = ev.score_generated(data, ev.NAIVE)
    # Measured (scripts/eval-waving): new 0.701, old 0.625, naive 0.551.
    assert new.prf()[2] >= 0.68
    assert new.prf()[2] >= old.prf()[2] + 0.05
    assert naive.prf()[2] <= new.prf()[2] - 0.1
    # False positives per negative action (of 10): measured hammer 0, punch 0, catch 0, throw 4,
    # draw_x 8, draw_tick 5, draw_circle 6, claps 0, reach 0, scratch 0, walk 0, idle 0.
    bounds = dict(hammer=1, punch=1, catch=1, throw_high=5, draw_x=9, draw_tick=6, draw_circle=7, clap_chest=1,
                  clap_overhead=1, reach_toy=0, scratch_head=1, walk_swing=0, idle=0)
    for action, most in bounds.items():
        assert new.marked[action] <= most, (action, new.marked[action])
    assert new.marked["hammer"] < old.marked["hammer"]  # hammering was the original rule's worst negative
    assert sum(new.marked[a] for a in gestures.POSITIVES) >= 32  # of 40


def test_streaming_detector_agrees_with_the_sequence_detector():
    seq = gestures.perform("wave_high", gestures.draw_subject(np.random.default_rng(7), 0), np.random.default_rng(8))
    whole = body._body.detect_waving(seq["joints"], seq["timestamps_s"], "kinect_v1", body.WaveOptions())["waving"]
    live = body.WaveDetector()
    streamed = np.array([live.push(j, t) for j, t in zip(seq["joints"], seq["timestamps_s"])])
    assert whole[seq["gesture"]].mean() > 0.5
    # The streaming one says "waving" from its min_legs-th stroke on and until the current leg
    # outlasts max_leg_s: never farther than that from a frame of the sequence detector's wave.
    assert streamed[seq["gesture"]].mean() > 0.3
    t, marked = seq["timestamps_s"], seq["timestamps_s"][whole]
    for time in t[streamed & ~whole]:
        assert np.any((marked <= time) & (marked >= time - body.WaveOptions().max_leg_s)), time
