"""A runner killed outright (SIGKILL, a power cut) loses at most about a second of its logs: the
trajectory's header is on disk from the start, and trajectory.csv and primitives.jsonl are flushed
at least once a second (issue 31: after 3 s, trajectory.csv used to be empty, without its header)."""
import json
import signal
import subprocess
import time

import pytest

from conftest import free_port, runner_path


def test_sigkill_loses_at_most_about_a_second_of_the_logs(tmp_path):
    runner = runner_path()
    out = tmp_path / "out"
    config = tmp_path / "run.json"
    config.write_text(json.dumps({
        "sources": [{"id": "kinect0", "kind": "synthetic", "streams": ["skeleton"], "fps": 30}],
        "modules": ["skeleton"], "publish": f"tcp://127.0.0.1:{free_port()}",
        "control": f"tcp://127.0.0.1:{free_port()}", "output": str(out), "duration_s": 60}))
    process = subprocess.Popen([str(runner), str(config), "--quiet"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        time.sleep(3.0)
        assert process.poll() is None, "the runner stopped by itself"
        process.send_signal(signal.SIGKILL)
        killed_at = time.time()
        process.wait(timeout=10)
    finally:
        if process.poll() is None:
            process.kill()
    lines = (out / "trajectory.csv").read_text().splitlines()
    assert lines and lines[0].startswith("timestamp_s,head_x_m"), lines[:1]
    assert len(lines) > 30, f"{len(lines) - 1} trajectory rows after 3 s at 30 fps"
    last_row_s = float(lines[-1].split(",")[0])  # the synthetic source's capture time: the wall clock
    assert killed_at - last_row_s < 1.5, f"trajectory.csv ends {killed_at - last_row_s:.2f} s before the kill"
    log = [json.loads(line) for line in (out / "primitives.jsonl").read_text().splitlines() if line.endswith("}")]
    assert log, "primitives.jsonl is empty"
    assert killed_at - log[-1]["published_s"] < 1.5, \
        f"primitives.jsonl ends {killed_at - log[-1]['published_s']:.2f} s before the kill"
