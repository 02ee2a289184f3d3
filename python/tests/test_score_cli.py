"""The Python contract: `python -m rigsense.sim --out DIR --seconds S --seed N` and
`python -m rigsense.score DIR --json` (one JSON object with the required keys); fixed seeds."""
import filecmp
import json
import os
import subprocess
import sys

from rigsense.score import REQUIRED


def run(*args):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=dict(os.environ), check=False)


def test_sim_and_score_command_lines(tmp_path):
    out = tmp_path / "s"
    done = run("-m", "rigsense.sim", "--out", str(out), "--seconds", "2", "--seed", "5", "--fps", "5")
    assert done.returncode == 0, done.stderr
    scored = run("-m", "rigsense.score", str(out), "--json")
    assert scored.returncode == 0, scored.stderr
    metrics = json.loads(scored.stdout)
    for key in REQUIRED:
        assert key in metrics
    assert metrics["arm_angle_error_deg_median"] is not None


def test_same_seed_same_session_other_seed_other_noise(tmp_path):
    for name, seed in (("a", 9), ("b", 9), ("c", 10)):
        assert run("-m", "rigsense.sim", "--out", str(tmp_path / name), "--seconds", "0.5", "--seed", str(seed),
                   "--fps", "4").returncode == 0
    same = filecmp.cmpfiles(tmp_path / "a", tmp_path / "b", ["kinect0/skeleton.csv", "camera1/colour/000001.jpg",
                                                              "kinect0/audio.wav"], shallow=False)
    assert len(same[0]) == 3, same
    other = filecmp.cmpfiles(tmp_path / "a", tmp_path / "c", ["kinect0/skeleton.csv"], shallow=False)
    assert len(other[1]) == 1


def test_bad_arguments_fail_cleanly(tmp_path):
    done = run("-m", "rigsense.sim", "--out", str(tmp_path / "x"), "--seconds", "-1")
    assert done.returncode == 2 and "seconds" in done.stderr
    done = run("-m", "rigsense.score", str(tmp_path / "nothing"), "--json")
    assert done.returncode == 2 and "session.json" in done.stderr


def test_score_landmark_model_is_used_and_a_bad_one_is_named(tmp_path):
    out = tmp_path / "s"
    assert run("-m", "rigsense.sim", "--out", str(out), "--seconds", "1", "--seed", "5", "--fps", "5").returncode == 0
    scored = run("-m", "rigsense.score", str(out), "--json", "--landmark-model", "turned")
    assert scored.returncode == 0, scored.stderr
    metrics = json.loads(scored.stdout)
    assert "LandmarkDetector.named('turned')" in metrics["kernels"]["camera_selection"]
    assert metrics["gaze_frames"] >= 1
    missing = tmp_path / "no_such_model.rsm"
    done = run("-m", "rigsense.score", str(out), "--json", "--landmark-model", str(missing))
    assert done.returncode == 2 and "no_such_model.rsm" in done.stderr


def test_corrupted_bytes_give_readable_errors_and_the_score_goes_on(tmp_path):
    """A corrupted session (found by flipping bytes in a copy): a bad byte in session.json is a
    FileError whose message survives (it quoted the byte raw and reached Python empty); a bad byte
    in a CSV line is an issue whose str() works (it raised UnicodeDecodeError); a colour index with
    a broken header is skipped and the scorer scores the rest (it failed on the empty stream)."""
    import shutil

    import pytest

    import rigsense
    from rigsense.score import score
    from rigsense.world import open_session

    out = tmp_path / "s"
    assert run("-m", "rigsense.sim", "--out", str(out), "--seconds", "1", "--seed", "6", "--fps", "5").returncode == 0
    broken = tmp_path / "broken"
    shutil.copytree(out, broken)
    manifest = (broken / "session.json").read_bytes()
    (broken / "session.json").write_bytes(manifest.replace(b'"version"', b'"vers\xe3\x80ion"', 1)[:-3])
    with pytest.raises(rigsense.FileError, match=r"session\.json.*not valid JSON.*\\xe3\\x80"):
        open_session(str(broken))

    (broken / "session.json").write_bytes(manifest)
    skeleton = broken / "kinect0" / "skeleton.csv"
    lines = skeleton.read_bytes().split(b"\n")
    lines[2] = b"\xff\xfe" + lines[2]
    skeleton.write_bytes(b"\n".join(lines))
    colour = broken / "camera0" / "colour.csv"
    colour.write_bytes(b"frame,timestamp_s,fi\xc3le" + colour.read_bytes().split(b"\n", 1)[1])
    issues = [str(issue) for issue in open_session(str(broken)).issues]
    assert any("skeleton.csv:3" in text and "\\xff\\xfe" in text for text in issues), issues
    assert any("camera0/colour.csv:1" in text and "stream skipped" in text for text in issues), issues
    metrics = score(str(broken))
    assert metrics["arm_angle_error_deg_median"] is not None and len(metrics["issues"]) == len(issues)
