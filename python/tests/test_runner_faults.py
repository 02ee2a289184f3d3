"""The built runner under issue 31's faults, end to end (the C++ tests cover the parts:
rig.ControlServer.* with a stand-in handler, rig.Session.AFrameTheDiskCannotTake... on the writer):
- the runner's own control socket given bytes that are not UTF-8 and a two-part request (each
  once killed the runner, exit 134, losing its logs and status.json);
- a recording whose disk refuses some frames (once: nothing said while it ran, index rows pointing
  at 0-byte images): each refused frame is counted in status at once and said in an event while
  the runner runs, the index never points at a missing or empty file, and recording goes on;
- a disk full when the recording ends (once: exit 2 before status.json, a 0-byte session.json.tmp
  left): the runner finishes, says it, exits 3, and the session replays;
- a replay of a long audio recording: the runner's peak memory does not grow with the WAV.
/dev/full (every write fails with ENOSPC) stands in for a full disk: a tmpfs of a few MB would
need a mount, which a test run may not have the rights to make."""
import csv
import json
import os
import shutil
import struct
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


def start_recording(tmp_path, streams):
    """The built runner recording a synthetic Kinect's `streams` at 30 fps into tmp_path/rec (for
    up to 30 s; outputs in tmp_path/out): (process, control endpoint, record folder, output folder)."""
    control = f"tcp://127.0.0.1:{free_port()}"
    record, out = tmp_path / "rec", tmp_path / "out"
    config = tmp_path / "record.json"
    config.write_text(json.dumps({
        "sources": [{"id": "kinect0", "kind": "synthetic", "streams": streams, "fps": 30}],
        "modules": ["skeleton"], "publish": f"tcp://127.0.0.1:{free_port()}", "control": control,
        "record": str(record), "output": str(out), "duration_s": 30}))
    process = subprocess.Popen([str(runner_path()), str(config), "--quiet"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
    return process, control, record, out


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
    process, control, record, out = start_recording(tmp_path, ["colour", "skeleton"])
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
        # the pipeline ran to its end, the recording lost frames: exit 3, not a clean 0
        stderr = process.stderr.read()
        assert process.returncode == 3, stderr
        assert "recording incomplete" in stderr and "10 frames not written" in stderr, stderr
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        context.destroy(0)
    final = json.loads((out / "status.json").read_text())
    assert final["recording"]["failed"] == len(refused), final["recording"]
    assert final["recording"]["complete"] is False and final["recording"]["close_error"] == "", final["recording"]
    rows = list(csv.DictReader((record / "kinect0" / "colour.csv").open()))
    assert len(rows) > 70, len(rows)
    for row in rows:  # every index row names a complete file (no missing or 0-byte image)
        image = record / "kinect0" / row["file"]
        assert image.is_file() and not image.is_symlink() and image.stat().st_size > 0, row
    assert [int(r["frame"]) for r in rows] == list(range(len(rows)))
    assert json.loads((record / "session.json").read_text())["duration_s"] > 2.0


def _manifest_streams(record):
    try:
        return sorted(s["name"] for s in json.loads((record / "session.json").read_text())["streams"])
    except (OSError, ValueError, KeyError):
        return []


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (writes fail with ENOSPC)")
def test_a_disk_full_when_the_recording_ends_is_said_the_run_finishes_and_the_session_replays(tmp_path):
    process, control, record, out = start_recording(tmp_path, ["colour", "skeleton", "audio"])
    context = zmq.Context()
    streams = ["kinect0/audio", "kinect0/colour", "kinect0/skeleton"]
    try:
        # the manifest is rewritten when a stream appears and at the end: once it names all three,
        # its next write is the one at close, and /dev/full takes its temporary's place
        assert wait_for(lambda: _manifest_streams(record) == streams, 10), _manifest_streams(record)
        os.symlink("/dev/full", record / "session.json.tmp")
        time.sleep(1.0)  # a second of frames after it
        assert json.loads(ask(context, control, [b'{"cmd":"shutdown"}']))["ok"]
        process.wait(timeout=15)
        stderr = process.stderr.read()
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        context.destroy(0)
    assert process.returncode == 3, stderr
    assert "frame sets" in stderr, stderr  # the summary is printed
    assert "recording incomplete" in stderr and "session.json: cannot write" in stderr, stderr
    final = json.loads((out / "status.json").read_text())
    assert final["recording"]["complete"] is False, final["recording"]
    assert "session.json: cannot write" in final["recording"]["close_error"], final["recording"]
    events = [json.loads(line)["event"] for line in (out / "events.jsonl").read_text().splitlines()]
    assert any(e.startswith("record: the recording is incomplete") and "not finalised" in e for e in events), events
    assert not os.path.lexists(record / "session.json.tmp")  # no temporary left behind
    assert _manifest_streams(record) == streams  # the manifest written when the last stream appeared
    rows = list(csv.DictReader((record / "kinect0" / "colour.csv").open()))
    assert len(rows) > 30, len(rows)
    # the session replays up to its last complete frame, and its reader skips nothing
    replay = subprocess.run([str(runner_path()), "--replay", str(record), "--fast", "--quiet", "--output",
                             str(tmp_path / "replay"), "--publish", f"tcp://127.0.0.1:{free_port()}",
                             "--control", f"tcp://127.0.0.1:{free_port()}"],
                            capture_output=True, text=True, timeout=60)
    assert replay.returncode == 0, replay.stderr
    assert "session issue" not in replay.stderr, replay.stderr
    replayed = [int(line.split()[1]) for line in replay.stderr.splitlines()
                if line.split()[:1] == ["kinect0/colour"]]
    assert replayed and replayed[0] >= len(rows) - 1, (replayed, len(rows), replay.stderr)


def _wav_with_seconds(recorded, path, seconds):
    """A copy of the recorded WAV's format (its fmt chunk) holding `seconds` of quiet noise."""
    data = recorded.read_bytes()
    assert data[:4] == b"RIFF" and data[8:12] == b"WAVE"
    at, fmt = 12, None
    while at + 8 <= len(data):
        size = struct.unpack_from("<I", data, at + 4)[0]
        if data[at:at + 4] == b"fmt ":
            fmt = data[at:at + 8 + size + (size & 1)]
        at += 8 + size + (size & 1)
    channels, rate = struct.unpack_from("<HI", fmt, 10)
    block = struct.unpack_from("<H", fmt, 20)[0]
    frames = int(seconds * rate)
    pattern = os.urandom(block * rate)  # one second, repeated: the content does not matter here
    body = pattern * int(seconds) + pattern[:block * (frames - rate * int(seconds))]
    with path.open("wb") as f:
        f.write(b"RIFF" + struct.pack("<I", 4 + len(fmt) + 8 + len(body)) + b"WAVE" + fmt)
        f.write(b"data" + struct.pack("<I", len(body)) + body)
    return len(body)


def _replay_peak_rss_kib(runner, session, out):
    """The replay's peak resident memory: its VmHWM (/proc/PID/status), read until it exits. Not
    wait4's ru_maxrss: that counts this Python process's memory, copied into the child before its
    exec, and it followed what the test had just allocated."""
    process = subprocess.Popen([str(runner), "--replay", str(session), "--fast", "--quiet", "--output", str(out),
                                "--publish", f"tcp://127.0.0.1:{free_port()}",
                                "--control", f"tcp://127.0.0.1:{free_port()}"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    peak = 0
    while process.poll() is None:
        try:
            for line in open(f"/proc/{process.pid}/status"):
                if line.startswith("VmHWM:"):
                    peak = max(peak, int(line.split()[1]))
        except (OSError, ValueError):
            pass  # ended between poll() and open()
        time.sleep(0.01)
    assert process.returncode == 0, f"replay of {session} exited {process.returncode}"
    assert peak > 0, "the replay ended before its memory was read"
    return peak


def test_replaying_a_long_audio_recording_keeps_memory_bounded(tmp_path):
    """Replay read the whole WAV into memory (10 minutes of 4-channel audio: 297 MB peak); it reads
    block by block as it plays. The bound comes from the session: the same session with 5 minutes
    of audio against 5 seconds may peak higher by at most a third of the long WAV's samples. Audio
    alone: a skeleton stream that ends first holds each later audio block in the matcher, and the
    replay then takes about as long as the audio."""
    runner = runner_path()
    base = tmp_path / "base"
    config = tmp_path / "record.json"
    config.write_text(json.dumps({
        "sources": [{"id": "kinect0", "kind": "synthetic", "streams": ["audio"], "fps": 30, "duration_s": 1}],
        "modules": ["skeleton"], "publish": f"tcp://127.0.0.1:{free_port()}",
        "control": f"tcp://127.0.0.1:{free_port()}", "record": str(base), "output": str(tmp_path / "out")}))
    subprocess.run([str(runner), str(config), "--quiet"], check=True, capture_output=True, timeout=30)
    recorded = base / "kinect0" / "audio.wav"
    peaks, sizes = {}, {}
    for name, seconds in (("short", 5), ("long", 300)):
        session = tmp_path / name
        shutil.copytree(base, session)
        sizes[name] = _wav_with_seconds(recorded, session / "kinect0" / "audio.wav", seconds)
        peaks[name] = _replay_peak_rss_kib(runner, session, tmp_path / f"{name}_out")
    growth = (peaks["long"] - peaks["short"]) * 1024
    assert growth < sizes["long"] / 3, (
        f"peak resident memory grew by {growth / 1e6:.1f} MB for a {sizes['long'] / 1e6:.1f} MB WAV "
        f"(short {peaks['short'] / 1024:.1f} MB, long {peaks['long'] / 1024:.1f} MB)")
