"""The runner's preview stream (docs/live-view.md): off by default, and with a "preview" section
JPEG thumbnails per sensor and the 3-D scene on /rigsense/preview/..., over the same PUB socket,
heard by a real ZeroMQ subscriber on loopback during a replay of the bundled session."""
import json
import subprocess
import threading
import time

import numpy as np
import pytest

from conftest import ROOT, free_port, run_runner, runner_path

SESSION = ROOT / "examples" / "sessions" / "sim-2s-seed1"
RIG = json.loads((SESSION / "rig.json").read_text())
SENSORS = sorted(s["id"] for s in RIG["sensors"])


def replay_config(**extra) -> dict:
    return {"sources": [{"id": "*", "kind": "replay", "uri": str(SESSION), "realtime": True, "speed": 1.0}],
            "robot_head": [0.0, 0.35, -0.25], "pupil_distance_m": 0.0521, **extra}


def listen(endpoint: str, stop: threading.Event, out: list):
    """Every multipart message on the endpoint, as lists of bytes, until `stop`."""
    import zmq
    socket = zmq.Context.instance().socket(zmq.SUB)
    socket.setsockopt(zmq.LINGER, 0)
    socket.setsockopt_string(zmq.SUBSCRIBE, "/rigsense/preview/")
    socket.connect(endpoint)
    while not stop.is_set():
        if socket.poll(100):
            out.append(socket.recv_multipart())
    socket.close(0)


def run_with_subscriber(config: dict, folder, name: str):
    """The runner on `config` with a subscriber to /rigsense/preview/ attached from the start."""
    pytest.importorskip("zmq")
    runner = runner_path()
    publish, control = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
    path = folder / f"{name}.json"
    path.write_text(json.dumps(config))
    heard, stop = [], threading.Event()
    listener = threading.Thread(target=listen, args=(publish, stop, heard))
    listener.start()
    time.sleep(0.3)  # the SUB connects (and retries) before the runner binds: no slow-joiner loss
    done = subprocess.run([str(runner), str(path), "--output", str(folder / name), "--quiet", "--publish", publish,
                           "--control", control], capture_output=True, text=True, timeout=120)
    time.sleep(0.3)
    stop.set()
    listener.join()
    assert done.returncode == 0, done.stderr
    return heard, json.loads((folder / name / "status.json").read_text())


def test_no_preview_without_the_section(tmp_path):
    heard, status = run_with_subscriber(replay_config(), tmp_path, "plain")
    assert status["frame_sets"] >= 10  # the session: 10 frames per stream
    assert heard == []
    assert "preview" not in status


def test_preview_thumbnails_and_scene_per_sensor(tmp_path):
    cv2 = pytest.importorskip("cv2")
    heard, status = run_with_subscriber(replay_config(preview={"fps": 4, "max_width": 320, "jpeg_quality": 70}),
                                        tmp_path, "preview")
    images = [m for m in heard if m[0] != b"/rigsense/preview/scene"]
    scenes = [json.loads(m[1]) for m in heard if m[0] == b"/rigsense/preview/scene"]
    # a 2 s replay of 5 fps frames at recorded speed, 4 previews a second: a frame every 0.2 s, so
    # every other one is due (0.4 s apart), 5 or 6 of each sensor's 10 frames
    assert 4 <= len(scenes) <= 9, len(scenes)
    assert status["preview"]["scenes"] == len(scenes)
    by_sensor = {}
    for parts in images:
        assert len(parts) == 3, "topic, header, JPEG"
        header = json.loads(parts[1])
        assert parts[0].decode() == "/rigsense/preview/" + header["sensor"]
        image = cv2.imdecode(np.frombuffer(parts[2], np.uint8), cv2.IMREAD_COLOR)
        assert image is not None, "the third part is a JPEG"
        assert image.shape[:2] == (header["height"], header["width"])
        assert header["width"] <= 320
        assert header["scale"] == pytest.approx(header["width"] / header["frame_width"])
        assert image.std() > 5, f"{header['sensor']}: a blank thumbnail"
        by_sensor.setdefault(header["sensor"], []).append(header)
    assert sorted(by_sensor) == SENSORS  # every camera and Kinect has its pane's frame
    for sensor, headers in by_sensor.items():
        assert 4 <= len(headers) <= 8, (sensor, len(headers))  # never more than 4 a second
        times = [h["timestamp_s"] for h in headers]
        assert min(b - a for a, b in zip(times, times[1:])) >= 0.2 - 1e-6, (sensor, times)
    # the 640-wide cameras are scaled down, the 320-wide Kinects are not
    assert {h["width"] for h in by_sensor["camera0"]} == {320}
    assert {h["scale"] for h in by_sensor["kinect0"]} == {1.0}
    assert status["preview"]["images"] == len(images)
    assert status["preview"]["encode_ms_per_image"] > 0
    assert status["preview"]["bytes"] == sum(len(part) for parts in heard for part in parts[1:])

    scene = scenes[-1]
    assert sorted(s["id"] for s in scene["rig"]["sensors"]) == SENSORS
    assert scene["robot_head"] == pytest.approx([0.0, 0.35, -0.25])
    with_people = [s for s in scenes if s["people"]]
    assert with_people, "the session's Kinect0 skeleton gives a person in the scene"
    person = with_people[-1]["people"][0]
    assert person["is_child"] is True and len(person["joints"]) == 10
    assert all(j is not None and len(j) == 3 for j in person["joints"])

    # the log is the primitives' record: no thumbnail in it
    log = (tmp_path / "preview" / "primitives.jsonl").read_text()
    assert "/rigsense/preview/" not in log
    assert status["messages"] == len(log.splitlines())


@pytest.mark.parametrize("section, error", [
    ({"fps": 4, "max_widht": 640}, "preview: unknown field 'max_widht'"),
    ({"fps": 0}, "preview.fps: must be in (0, 30]"),
    ({"max_width": 8}, "preview.max_width: must be in [32, 4096]"),
    ({"fps": "fast"}, "preview.fps: must be a number"),
])
def test_a_bad_preview_section_is_refused(tmp_path, section, error):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(replay_config(preview=section)))
    done = subprocess.run([str(runner_path()), str(path), "--output", str(tmp_path / "out"), "--quiet",
                           "--publish", f"tcp://127.0.0.1:{free_port()}", "--control", f"tcp://127.0.0.1:{free_port()}"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert error in done.stderr, done.stderr


def test_preview_enabled_false_keeps_it_off(tmp_path):
    messages = run_runner(replay_config(preview={"enabled": False, "fps": 4}), tmp_path)
    assert messages and not any(m["topic"].startswith("/rigsense/preview/") for m in messages)
    status = json.loads((tmp_path / "run" / "status.json").read_text())
    assert "preview" not in status
