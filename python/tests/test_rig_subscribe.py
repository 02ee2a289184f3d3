"""A real ZeroMQ subscriber in Python receives every primitive topic from a replay.

The session is made here: the runner records two synthetic sensors to the session format, then
replays that recording while rigsense.rig.subscribe listens on loopback. Every wait is bounded.
"""
import json
import os
import subprocess
import threading
from pathlib import Path

import pytest
from conftest import free_port

from rigsense import rig

BUILD = Path(os.environ.get("RIGSENSE_BUILD_DIR", Path(__file__).resolve().parents[2] / "build"))
RUNNER = BUILD / "src" / "apps" / "rigsense-runner"


def runner_or_skip() -> Path:
    if not RUNNER.exists():
        pytest.skip(f"rigsense-runner not built at {RUNNER} (build target rigsense-runner)")
    return RUNNER


def write_config(path: Path, **fields) -> Path:
    path.write_text(json.dumps(fields, indent=2))
    return path


def test_subscriber_receives_every_primitive_topic_from_a_replay(tmp_path):
    runner = runner_or_skip()
    session = tmp_path / "session"
    record = write_config(
        tmp_path / "record.json",
        sources=[
            {"id": "camera0", "kind": "synthetic", "streams": ["colour"], "fps": 30, "width": 160, "height": 120},
            {"id": "kinect0", "kind": "synthetic", "streams": ["skeleton"], "fps": 30},
        ],
        publish=f"tcp://127.0.0.1:{free_port()}", control=f"tcp://127.0.0.1:{free_port()}",
        output=str(tmp_path / "record_out"), record=str(session), duration_s=1.5)
    subprocess.run([str(runner), str(record), "--quiet"], check=True, timeout=30, capture_output=True)
    assert (session / "session.json").exists()

    publish = f"tcp://127.0.0.1:{free_port()}"
    received = []
    listener = threading.Thread(
        target=lambda: received.extend(rig.subscribe(publish, "/sensoryInterpretation/", timeout_s=4.0)))
    listener.start()  # connects before the runner binds: ZeroMQ retries until it is there
    replay = subprocess.run(
        [str(runner), "--replay", str(session), "--publish", publish, "--control", f"tcp://127.0.0.1:{free_port()}",
         "--output", str(tmp_path / "replay_out"), "--quiet"],
        timeout=60, capture_output=True, text=True)
    listener.join(timeout=30)
    assert replay.returncode == 0, replay.stderr
    topics = {m["topic"] for m in received}
    missing = [t for t in rig.PRIMITIVE_TOPICS if t not in topics]
    assert not missing, f"never received: {missing}"
    valid = [m for m in received if m["function"] == "getBodyPose" and m["state"] == 1]
    assert valid and len(valid[0]["vector"]) == 30
    # The log holds every message published, the subscriber's ones included.
    log = rig.read_log(tmp_path / "replay_out" / "primitives.jsonl")
    status = json.loads((tmp_path / "replay_out" / "status.json").read_text())
    assert len(log) == status["messages"]
    assert {m["topic"] for m in log} >= set(rig.PRIMITIVE_TOPICS)


def test_subscribe_rejects_bad_arguments():
    with pytest.raises(ValueError, match="address"):
        next(rig.subscribe("127.0.0.1:5560"))
    with pytest.raises(ValueError, match="topics"):
        next(rig.subscribe("tcp://127.0.0.1:1", [1]))
    with pytest.raises(ValueError, match="timeout_s"):
        next(rig.subscribe("tcp://127.0.0.1:1", None, timeout_s=0))
