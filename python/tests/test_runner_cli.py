"""rigsense-runner's command line (issue 31): numbers are checked and named, and keygen prints the
key names the config reads, so a pasted pair turns CURVE on instead of being ignored."""
import json
import subprocess

import pytest

from conftest import ROOT, free_port, runner_path

SESSION = ROOT / "examples" / "sessions" / "sim-2s-seed1"


@pytest.mark.parametrize("option,value", [("--speed", "abc"), ("--speed", "-1"), ("--duration", "0"),
                                          ("--pupil-distance", "6cm"), ("--speed", "nan")])
def test_a_bad_number_is_refused_naming_the_option(option, value, tmp_path):
    run = subprocess.run([str(runner_path()), "--replay", str(SESSION), option, value, "--output", str(tmp_path)],
                         capture_output=True, text=True, timeout=30)
    assert run.returncode != 0
    assert f"{option}: must be a positive number, got '{value}'" in run.stderr, run.stderr


def test_keygen_prints_the_names_a_curve_bind_reads(tmp_path):
    keys = json.loads(subprocess.run([str(runner_path()), "keygen"], capture_output=True, text=True, check=True).stdout)
    assert sorted(keys) == ["server_public", "server_secret"] and all(len(v) == 40 for v in keys.values())
    config = tmp_path / "curve.json"
    config.write_text(json.dumps({
        "sources": [{"id": "kinect0", "kind": "synthetic", "streams": ["skeleton"], "duration_s": 0.5}],
        "modules": ["skeleton"], "publish": {"bind": f"tcp://127.0.0.1:{free_port()}", "curve": keys},
        "control": f"tcp://127.0.0.1:{free_port()}", "output": str(tmp_path / "out")}))
    run = subprocess.run([str(runner_path()), str(config), "--quiet"], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stderr
