"""An external body tracker on loopback, as separate processes (issue 26, part 1).

`python -m rigsense.rig play-skeleton` plays a real UTKinect-Action3D episode (Kinect v1, the part
with waveHands) into a runner whose kinect0 is a `tracker` source, at recorded speed, with a clock
endpoint; the runner records what it receives. Checked: every skeleton sent arrives; the live
F4 is the file's upper body moved into the world by the rig's pose (an oracle independent of the
runner); and the live F2, F3, F4, F9, F20 and F24 equal those of a replay of the recording.
"""
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import data_path, free_port, run_runner, runner_path, ROOT
from rigsense import body, geometry, rig, world

EPISODE = "skeleton/UTKinect-Action3D/joints/joints_s01_e01.txt"
TOPICS = {name: f"/sensoryInterpretation/{name}:o" for name in
          ("getArmAngle", "getBody", "getBodyPose", "getHands", "identifyTrajectory", "trackHand")}


def by_topic(log):
    out = {}
    for m in log:
        out.setdefault(m["topic"], []).append(m)
    return out


def test_a_recorded_episode_played_as_a_live_tracker_gives_the_replay_primitives(tmp_path):
    episode = data_path(EPISODE)
    runner = runner_path()
    # The bundled rig, with kinect0 where a Kinect with y up sees UTKinect's subject: turned 30 deg
    # about the vertical and moved (the simulator's own kinect0 is upside down, camera y down).
    rig_json = json.loads((ROOT / "examples" / "sessions" / "sim-2s-seed1" / "rig.json").read_text())
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    for sensor in rig_json["sensors"]:
        if sensor["id"] == "kinect0":
            sensor["world_from_sensor"] = {"R": [[c, 0, s], [0, 1, 0], [-s, 0, c]], "t": [0.4, 0.1, -0.3]}
    rig_file = tmp_path / "rig.json"
    rig_file.write_text(json.dumps(rig_json))
    recording = body.load_utkinect(str(episode))
    t0 = float(recording["timestamps_s"][0])
    start_s, duration_s = 60.5 - t0, 7.0  # waveHands is frames 1834-2064 (61.1-68.8 s at 30 fps)
    publish, clock = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
    config = tmp_path / "live.json"
    config.write_text(json.dumps({
        "rig": str(rig_file), "modules": ["skeleton"], "record": str(tmp_path / "recorded"),
        "sources": [{"id": "kinect0", "kind": "tracker", "uri": publish, "clock_endpoint": clock}],
        "duration_s": 60}))
    live = subprocess.Popen([str(runner), str(config), "--quiet", "--output", str(tmp_path / "live"),
                             "--publish", f"tcp://127.0.0.1:{free_port()}",
                             "--control", f"tcp://127.0.0.1:{free_port()}"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        sender = subprocess.run(
            [sys.executable, "-m", "rigsense.rig", "play-skeleton", str(episode), "--publish", publish,
             "--clock", clock, "--sensor", "kinect0", "--start-s", str(start_s), "--duration-s", str(duration_s),
             "--wait-s", "20"], capture_output=True, text=True, timeout=60)
        assert sender.returncode == 0, sender.stderr
        time.sleep(0.5)
    finally:
        live.send_signal(signal.SIGINT)
        _, stderr = live.communicate(timeout=30)
    assert live.returncode == 0, stderr
    sent = int(sender.stderr.split("sent ")[-1].split()[0])
    assert sent > 30  # 7 s of the recording (about 7 skeletons a second in this part)

    live_log = by_topic(rig.read_log(tmp_path / "live" / "primitives.jsonl"))
    poses = [m for m in live_log[TOPICS["getBodyPose"]] if m["state"] == 1]
    assert len(poses) == sent, f"{len(poses)} valid F4 of {sent} skeletons sent"

    # Oracle: the file's joints, onto the upper body, into the world by the rig's kinect0 pose.
    t = recording["timestamps_s"] - t0
    keep = (t >= start_s) & (t <= start_s + duration_s)
    upper = body.convert_joints(recording["joints"][keep], "kinect_v1", "upper_body")
    world_from_kinect = geometry.load_rig(str(rig_file)).sensor("kinect0").world_from_sensor
    expected = np.stack([world_from_kinect * frame for frame in upper])
    got = np.array([m["vector"] for m in poses], dtype=float).reshape(-1, 10, 3)
    assert got.shape == expected.shape
    assert np.nanmax(np.abs(got - expected)) < 1e-6

    # The recording holds what arrived, on the runner's clock.
    recorded = world.open_session(str(tmp_path / "recorded")).find("kinect0", "skeleton")
    assert len(recorded) == sent
    assert np.nanmax(np.abs(np.asarray(recorded.joints) - upper)) < 1e-3  # the CSV keeps 0.1 mm or better
    # the session clock starts at the recording's start: one offset from the runner's wall clock
    live_times = np.array([m["timestamp_s"] for m in poses])
    session_from_live = float(np.asarray(recorded.timestamps_s)[0] - live_times[0])
    assert np.abs(np.asarray(recorded.timestamps_s) - (live_times + session_from_live)).max() < 1e-3
    # paced as recorded: the live stamps' spacing follows the file's (the clock offset is ~0 here)
    assert np.abs(np.diff(live_times) - np.diff(t[keep])).max() < 0.05

    replay_log = by_topic(run_runner({"modules": ["skeleton"], "sources": [
        {"id": "*", "kind": "replay", "uri": str(tmp_path / "recorded"), "realtime": False}]}, tmp_path, "replay"))
    for name, topic in TOPICS.items():
        live_valid = [m for m in live_log[topic] if m["state"] == 1]
        replay_valid = [m for m in replay_log[topic] if m["state"] == 1]
        assert live_valid, f"{name}: no valid message live"
        assert len(live_valid) == len(replay_valid), name
        replay_times = np.array([m["timestamp_s"] for m in replay_valid])
        for m in live_valid:
            nearest = int(np.argmin(np.abs(replay_times - (m["timestamp_s"] + session_from_live))))
            assert abs(replay_times[nearest] - (m["timestamp_s"] + session_from_live)) < 1e-3, name
            a = np.asarray(m["vector"], dtype=float)
            b = np.asarray(replay_valid[nearest]["vector"], dtype=float)
            tolerance = 0.01 if name == "getArmAngle" else 1e-3  # degrees; metres (1 mm); F20 0/1
            assert np.allclose(a, b, atol=tolerance, equal_nan=True), (name, m["timestamp_s"], a, b)
    waving = [m["vector"][0] for m in live_log[TOPICS["identifyTrajectory"]] if m["state"] == 1]
    assert max(waving) == 1, "the waveHands part is recognised as waving live"


def test_the_sender_refuses_bad_arguments_and_says_why(tmp_path):
    azure = body.joint_names("azure_kinect")
    assert len(azure) == 32 and azure[3] == "NECK" and azure[26] == "HEAD"
    with rig.BodySender(f"tcp://127.0.0.1:{free_port()}", "kinect1", "azure_kinect") as sender:
        joints = np.full((32, 3), np.nan)
        joints[26] = (0.0, 0.5, 2.0)
        assert sender.message([{"joints": joints}])["bodies"][0]["joints"] == {"HEAD": [0.0, 0.5, 2.0, 1.0]}
    with pytest.raises(ValueError, match="joint_set"):
        rig.BodySender(f"tcp://127.0.0.1:{free_port()}", "kinect0", "kinect_v3")
    with rig.BodySender(f"tcp://127.0.0.1:{free_port()}", "kinect0", "kinect_v2") as sender:
        with pytest.raises(ValueError, match=r"\(25, 3\)"):
            sender.send([{"joints": np.zeros((20, 3))}])
        payload = sender.message([{"id": 3, "joints": {"Head": (0.1, 0.2, 1.5)}}], time_s=5.0)
        assert payload["bodies"][0]["joints"]["Head"] == [0.1, 0.2, 1.5]
        assert payload["joint_set"] == "kinect_v2" and payload["time_s"] == 5.0
    done = subprocess.run([sys.executable, "-m", "rigsense.rig", "play-skeleton", str(tmp_path / "missing.txt")],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2 and "no such file" in done.stderr
    done = subprocess.run([sys.executable, "-m", "rigsense.rig", "--help"], capture_output=True, text=True, timeout=30)
    assert done.returncode == 0 and "play-skeleton" in done.stdout
