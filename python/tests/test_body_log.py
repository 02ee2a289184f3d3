"""Trajectory log: incremental writes, round trip, cut-off last line, bad files."""
import numpy as np
import pytest

import rigsense
import rigsense.body as body


def test_round_trip_and_a_crash_loses_at_most_the_last_line(tmp_path):
    path = tmp_path / "log.csv"
    writer = body.TrajectoryLogWriter(str(path), "kinect_v2")
    rng = np.random.default_rng(1)
    written = []
    for i in range(4):
        joints = rng.normal(size=(25, 3))
        joints[i] = np.nan  # not tracked
        assert writer.write(joints, 1.7e9 + 0.033 * i, body_id=2)
        written.append(joints)
        # Every line is on disk as soon as it is written (the writer is still open).
        assert len(body.read_trajectory_log(str(path))["timestamps_s"]) == i + 1
    assert not writer.write(written[0], 1.0)  # clock went backwards
    assert writer.out_of_order_dropped == 1
    del writer
    log = body.read_trajectory_log(str(path))
    assert log["joint_set"] == "kinect_v2"
    np.testing.assert_allclose(log["joints"], np.array(written), atol=1e-6)
    assert np.all(log["body_ids"] == 2)
    header = path.read_text().splitlines()[0].split(",")
    assert header[:3] == ["timestamp_s", "body_id", "SpineBase_x"]
    text = path.read_bytes()
    path.write_bytes(text[:-20])  # a crash in the middle of the last line
    cut = body.read_trajectory_log(str(path))
    assert cut["truncated_last_line"] and len(cut["timestamps_s"]) == 3


def test_bad_files_raise_file_error(tmp_path):
    empty = tmp_path / "empty.txt"
    empty.write_text("")
    with pytest.raises(rigsense.FileError):
        body.load_utkinect(str(empty))
    with pytest.raises(rigsense.FileError):
        body.read_trajectory_log(str(empty))
    with pytest.raises(rigsense.FileError):
        body.load_utkinect(str(tmp_path / "missing.txt"))
    bad = tmp_path / "bad.txt"
    bad.write_text("1 2 3\n")
    with pytest.raises(rigsense.FileError, match="bad.txt:1"):
        body.load_utkinect(str(bad))
    with pytest.raises(ValueError, match="joint_set"):
        body.TrajectoryLogWriter(str(tmp_path / "x.csv"), "kinect_v7")
