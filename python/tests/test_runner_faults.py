"""The built runner under two of issue 31's faults, end to end (the C++ tests cover the parts:
rig.ControlServer.* with a stand-in handler, rig.Session.AFrameTheDiskCannotTake... on the writer):
- the runner's own control socket given bytes that are not UTF-8 and a two-part request (each
  once killed the runner, exit 134, losing its logs and status.json);
- a recording whose disk refuses some frames (once: nothing said while it ran, index rows pointing
  at 0-byte images): each refused frame is counted in status at once and said in an event while
  the runner runs, the index never points at a missing or empty file, and recording goes on."""
import csv
import json
import os
import subprocess
import time

import pytest

from conftest import free_port, runner_path

zmq = pytest.importorskip("zmq")


def ask(context, endpoint, parts, timeout_ms=3000):
    """The reply to a request of `parts` (bytes), or None when none came in time."""
    s = context.socket(zmq.REQ)
    s.setsockopt(zmq.LINGER, 0)
    s.connect(endpoint)
    s.send_multipart(parts)
    reply = s.recv() if s.poll(timeout_ms) else None
    s.close()
    return reply


def status_of(context, control):
    reply = ask(context, control, [b'{"cmd":"status"}'], 1000)
    return json.loads(reply) if reply else None


def wait_for(predicate, timeout_s):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    return None


def test_the_runners_control_socket_answers_bad_bytes_and_a_two_part_request(tmp_path):
    runner = runner_path()
    control = f"tcp://127.0.0.1:{free_port()}"
    config = tmp_path / "run.json"
    config.write_text(json.dumps({
        "sources": [{"id": "kinect0", "kind": "synthetic", "streams": ["skeleton"], "fps": 30}],
        "modules": ["skeleton"], "publish": f"tcp://127.0.0.1:{free_port()}", "control": control,
        "output": str(tmp_path / "out"), "duration_s": 30}))
    process = subprocess.Popen([str(runner), str(config), "--quiet"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
    context = zmq.Context()
    try:
        assert wait_for(lambda: status_of(context, control), 10), "the runner's control socket never answered"
        for parts in ([b"\xa8"], [b'{"cmd":"status"}\xff'], [b'{"cmd":"st\xc3\x28tus"}'],
                      [b'{"cmd":"set_threshold","name":"sound_level","value":"\xff"}'],
                      [b'{"cmd":', b'"status"}']):
            reply = ask(context, control, parts)
            assert process.poll() is None, f"the runner died ({process.returncode}) on {parts}"
            assert reply is not None, f"no reply to {parts}"
            answer = json.loads(reply)
            assert answer["ok"] is False and answer["error"].startswith("bad request"), (parts, answer)
        assert status_of(context, control)["ok"]
        assert json.loads(ask(context, control, [b'{"cmd":"shutdown"}']))["ok"]
        process.wait(timeout=15)
        assert process.returncode == 0, process.stderr.read()
        assert (tmp_path / "out" / "status.json").exists()
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        context.destroy(0)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (writes fail with ENOSPC)")
def test_frames_the_disk_refuses_are_said_at_once_left_out_whole_and_recording_goes_on(tmp_path):
    runner = runner_path()
    control = f"tcp://127.0.0.1:{free_port()}"
    record, out = tmp_path / "rec", tmp_path / "out"
    config = tmp_path / "record.json"
    config.write_text(json.dumps({
        "sources": [{"id": "kinect0", "kind": "synthetic", "streams": ["colour", "skeleton"], "fps": 30}],
        "modules": ["skeleton"], "publish": f"tcp://127.0.0.1:{free_port()}", "control": control,
        "record": str(record), "output": str(out), "duration_s": 30}))
    process = subprocess.Popen([str(runner), str(config), "--quiet"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
    context = zmq.Context()
    refused = [f"{n:06d}.jpg" for n in range(60, 70)]  # frames 2 s ahead at 30 fps
    try:
        colour = record / "kinect0" / "colour"
        assert wait_for(colour.is_dir, 10), "the recording never started"
        # /dev/full in place of ten coming frames: a write there fails with ENOSPC, as on a full disk
        for name in refused:
            os.symlink("/dev/full", colour / name)

        def said():
            s = status_of(context, control)
            if not s or s.get("recording", {}).get("failed", 0) < len(refused):
                return None
            return s if any(e.startswith("record: ") and "frames not written" in e for e in s["events"]) else None

        status = wait_for(said, 15)
        assert status, f"the refused frames were not said while the runner ran: {status_of(context, control)}"
        assert status["recording"]["failed"] == len(refused), status["recording"]
        assert "cannot write" in status["recording"]["last_error"], status["recording"]
        written = status["recording"]["written"]
        # recording goes on: more frames are written after the refused ones
        assert wait_for(lambda: (status_of(context, control) or {}).get("recording", {}).get("written", 0)
                        > written + 30, 10), "recording did not go on after the refused frames"
        assert json.loads(ask(context, control, [b'{"cmd":"shutdown"}']))["ok"]
        process.wait(timeout=15)
        assert process.returncode == 0, process.stderr.read()
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        context.destroy(0)
    final = json.loads((out / "status.json").read_text())
    assert final["recording"]["failed"] == len(refused), final["recording"]
    rows = list(csv.DictReader((record / "kinect0" / "colour.csv").open()))
    assert len(rows) > 70, len(rows)
    for row in rows:  # every index row names a complete file (no missing or 0-byte image)
        image = record / "kinect0" / row["file"]
        assert image.is_file() and not image.is_symlink() and image.stat().st_size > 0, row
    assert [int(r["frame"]) for r in rows] == list(range(len(rows)))
    assert json.loads((record / "session.json").read_text())["duration_s"] > 2.0
