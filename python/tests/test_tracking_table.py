"""Table detection and tracking on the synthetic table videos (rigsense.table_sim), against
their exact ground truth; bad input."""
import numpy as np
import pytest

import rigsense.tracking as T
from rigsense import table_sim


def test_detection_finds_every_uncovered_toy_of_the_first_frame():
    for seed in range(3):
        video = table_sim.make_video(seed=seed, n_frames=10)
        found = T.detect_table_objects(video.frames[0])
        assert found.success and found.table_found
        truth = np.array([t["centre_px"] for t in video.truth[0]])
        assert len(found.centres) == len(truth)
        for c in truth:
            assert np.min(np.linalg.norm(found.centres - c, axis=1)) < 1.5
        assert found.table_mask.dtype == np.uint8 and found.table_mask.shape == video.frames[0].shape[:2]


def test_tracking_a_video_gives_mota_above_0_95_and_no_id_switch_on_visible_toys():
    # the default run keeps to two videos; scripts/eval-tracking --part table runs twenty
    for seed in (0, 4):
        video = table_sim.make_video(seed=seed)
        result = table_sim.evaluate(video, T.TableObjectTracker())
        assert result["mota"] >= 0.95, result
        assert result["id_switches_visible"] == 0
        assert result["picked_detected"], result["events"]
        assert result["false_pickups"] == 0


def test_heights_above_the_fitted_table_match_the_toys():
    video = table_sim.make_video(seed=2)  # the first 12 frames: before the hand comes
    tracker = T.TableObjectTracker()
    for k in range(12):
        frame = tracker.process(video.frames[k], video.depths[k], video.K)
    ok, normal, offset, rms = frame.plane
    assert ok and rms < 0.01
    truth = {t["id"]: t for t in video.truth[11]}
    for centre, height in zip(frame.centres, frame.heights):
        nearest = min(truth.values(), key=lambda t: np.linalg.norm(t["centre_px"] - centre))
        # the blob centre sees the toy's top or a side face: between 0 and the toy's height
        assert -0.01 < height < nearest["height_m"] + 0.01
    slots = np.asarray(frame.slots)
    assert slots[3] == 1.0 and slots[7] == 1.0, slots


def test_bad_input_gives_clear_results():
    empty = T.detect_table_objects(np.zeros((0, 0, 3), np.uint8))
    assert not empty.success
    dark = T.detect_table_objects(np.full((120, 160, 3), 40, np.uint8))
    assert not dark.success and not dark.table_found
    tracker = T.TableObjectTracker()
    assert not tracker.process(np.full((120, 160, 3), 40, np.uint8)).success
    with pytest.raises(ValueError, match="bgr"):
        T.detect_table_objects(np.zeros((10, 10), np.float32))
    with pytest.raises(ValueError, match="unknown option"):
        T.TableDetectionOptions(no_such=1)
    with pytest.raises(ValueError, match="K"):
        tracker.process(np.zeros((10, 10, 3), np.uint8), np.zeros((10, 10), np.float32))
