"""rigsense-runner's command line (issue 31): numbers are checked and named, and keygen prints the
key names the config reads, so a pasted pair turns CURVE on instead of being ignored."""
import json
import os
import socket
import subprocess
from pathlib import Path

import pytest

BUILD = Path(os.environ.get("RIGSENSE_BUILD_DIR", Path(__file__).resolve().parents[2] / "build"))
RUNNER = BUILD / "src" / "apps" / "rigsense-runner"
SESSION = Path(__file__).resolve().parents[2] / "examples" / "sessions" / "sim-2s-seed1"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(autouse=True)
def runner_built():
    if not RUNNER.exists():
        pytest.skip(f"rigsense-runner not built at {RUNNER}")


@pytest.mark.parametrize("option,value", [("--speed", "abc"), ("--speed", "-1"), ("--duration", "0"),
                                          ("--pupil-distance", "6cm"), ("--speed", "nan")])
def test_a_bad_number_is_refused_naming_the_option(option, value, tmp_path):
    run = subprocess.run([str(RUNNER), "--replay", str(SESSION), option, value, "--output", str(tmp_path)],
                         capture_output=True, text=True, timeout=30)
    assert run.returncode != 0
    assert f"{option}: must be a positive number, got '{value}'" in run.stderr, run.stderr


def test_keygen_prints_the_names_a_curve_bind_reads(tmp_path):
    keys = json.loads(subprocess.run([str(RUNNER), "keygen"], capture_output=True, text=True, check=True).stdout)
    assert sorted(keys) == ["server_public", "server_secret"] and all(len(v) == 40 for v in keys.values())
    config = tmp_path / "curve.json"
    config.write_text(json.dumps({
        "sources": [{"id": "kinect0", "kind": "synthetic", "streams": ["skeleton"], "duration_s": 0.5}],
        "modules": ["skeleton"], "publish": {"bind": f"tcp://127.0.0.1:{free_port()}", "curve": keys},
        "control": f"tcp://127.0.0.1:{free_port()}", "output": str(tmp_path / "out")}))
    run = subprocess.run([str(RUNNER), str(config), "--quiet"], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stderr
