"""Every runner example in examples/runner runs as shipped, from a fresh clone.

The examples folder (configs and the bundled session) is copied to a temporary "clone", so the
configs' relative paths (rig, replay session, record folder) resolve exactly as they would for a
user, and nothing is written into the source tree. Only what a user passes on the command line
anyway is overridden, and ports: --output, free loopback ports for publish and control and for
the sources' loopback endpoints, and, for the live configs that run until stopped, --duration.
The shipped ports may be taken: docs/runner.md's BodySender example, which test_docs_code_blocks
runs beside this test, binds the live rig's tracker port 5570 and sends a body, and the live
rig's kinect0 tracker made a frame set of it. A replay must publish primitives; a live config
without its devices must start, say why it has no data, and stop cleanly.
"""
import json
import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT, free_port, runner_path

from rigsense import rig

EXAMPLES = ROOT / "examples"
CONFIGS = sorted((EXAMPLES / "runner").glob("*.json"))

# Runs until stopped without devices: long enough to try each source once, short for the suite.
LIVE_DURATION_S = 2.0


def events_of(out: Path) -> list:
    return [json.loads(line)["event"] for line in (out / "events.jsonl").read_text().splitlines()]


def check_replay(out: Path, status: dict, events: list):
    messages = list(rig.read_log(out / "primitives.jsonl"))
    assert len(messages) > 50, f"{len(messages)} messages"
    assert status["frame_sets"] > 0 and status["ok"], status
    assert "every source has ended" in events


def check_live_rig(out: Path, status: dict, events: list):
    # Each absent device is named (the USB cameras by OpenCV, the Kinects by libfreenect) and
    # the trackers say that nothing arrived; none of that is an error exit.
    for source in ("camera0", "camera1", "camera2", "kinect0", "kinect1"):
        assert any(e.startswith(source) and "device not found" in e for e in events), (source, events)
    assert "duration reached" in events
    assert status["frame_sets"] == 0


def check_node(out: Path, status: dict, events: list):
    assert any("kinect0 (openni2)" in e and "device not found" in e for e in events), events
    assert any("kinect0 (tracker)" in e and "no body message" in e for e in events), events
    assert status["mode"] == "node" and "duration reached" in events


def check_fuse(out: Path, status: dict, events: list):
    # The fuser's nodes (other PCs) are absent: it keeps running and reports them not live.
    assert status["mode"] == "fuse" and "duration reached" in events
    assert set(status["nodes"]) == {"pc1", "pc2"}
    assert all(not n["live"] and n["failed_probes"] > 0 for n in status["nodes"].values()), status["nodes"]


# name -> (runs until stopped, check); a new example must say here what it produces.
EXPECTED = {
    "replay-session": (False, check_replay),
    "live-rig": (True, check_live_rig),
    "node": (True, check_node),
    "fuse": (True, check_fuse),
}


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("clone")
    shutil.copytree(EXAMPLES, root / "examples")
    return root


def test_every_example_is_covered():
    assert CONFIGS, "no examples/runner/*.json"
    assert {c.stem for c in CONFIGS} == set(EXPECTED)


def with_free_source_ports(config_path: Path) -> Path:
    """The config at `config_path` with each source's loopback endpoint (a tracker's uri and
    clock_endpoint) moved to a free port; the rest as shipped."""
    config = json.loads(config_path.read_text())
    for source in config.get("sources", []):
        for key in ("uri", "clock_endpoint"):
            if str(source.get(key, "")).startswith("tcp://127.0.0.1:"):
                source[key] = f"tcp://127.0.0.1:{free_port()}"
    config_path.write_text(json.dumps(config, indent=2))
    return config_path


@pytest.mark.parametrize("config", CONFIGS, ids=lambda c: c.stem)
def test_example_runs_as_shipped(config, clone, tmp_path):
    live, check = EXPECTED[config.stem]
    out = tmp_path / "out"
    config_in_clone = with_free_source_ports(clone / "examples" / "runner" / config.name)
    command = [str(runner_path()), str(config_in_clone), "--quiet",
               "--output", str(out), "--publish", f"tcp://127.0.0.1:{free_port()}",
               "--control", f"tcp://127.0.0.1:{free_port()}"]
    if live:
        command += ["--duration", str(LIVE_DURATION_S)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=30)
    assert done.returncode == 0, done.stderr
    check(out, json.loads((out / "status.json").read_text()), events_of(out))
