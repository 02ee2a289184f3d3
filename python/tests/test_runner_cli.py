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


def test_a_second_run_into_one_folder_keeps_the_first_runs_outputs(tmp_path):
    """Issue 31: a run into a folder with a previous run's outputs deleted its primitives.jsonl.
    They now move to OUTPUT/previous/<UTC time>/ (said in an event); --overwrite replaces them."""
    out = tmp_path / "out"

    def run(*extra):
        subprocess.run([str(runner_path()), "--replay", str(SESSION), "--fast", "--output", str(out), "--quiet",
                        "--publish", f"tcp://127.0.0.1:{free_port()}", "--control", f"tcp://127.0.0.1:{free_port()}",
                        *extra], check=True, capture_output=True, timeout=60)

    run()
    first = (out / "primitives.jsonl").read_text()
    assert first
    run()
    kept = list((out / "previous").iterdir())
    assert len(kept) == 1 and (kept[0] / "primitives.jsonl").read_text() == first
    assert (kept[0] / "status.json").exists() and (kept[0] / "trajectory.csv").exists()
    events = [json.loads(line)["event"] for line in (out / "events.jsonl").read_text().splitlines()]
    assert any("previous run's outputs in this folder moved to" in e for e in events), events
    run("--overwrite")
    assert len(list((out / "previous").iterdir())) == 1  # replaced, not kept


def test_recording_a_replay_says_there_is_nothing_to_record_and_a_session_takes_an_empty_folder(tmp_path):
    config = tmp_path / "record.json"
    config.write_text(json.dumps({"sources": [{"id": "*", "kind": "replay", "uri": str(SESSION), "realtime": False}],
                                  "modules": ["skeleton"], "record": str(tmp_path / "rec"),
                                  "output": str(tmp_path / "out")}))
    command = [str(runner_path()), str(config), "--quiet", "--publish", f"tcp://127.0.0.1:{free_port()}",
               "--control", f"tcp://127.0.0.1:{free_port()}"]
    subprocess.run(command, check=True, capture_output=True, timeout=60)
    events = [json.loads(line)["event"] for line in (tmp_path / "out" / "events.jsonl").read_text().splitlines()]
    assert any("not recorded (a replay's session is on disk already); nothing to record" in e for e in events), events
    # a folder that holds someone's files is not recorded into (its index files would be replaced)
    (tmp_path / "busy" / "camera0").mkdir(parents=True)
    (tmp_path / "busy" / "camera0" / "colour.csv").write_text("keep me\n")
    config.write_text(json.dumps({"sources": [{"id": "camera0", "kind": "synthetic", "streams": ["colour"],
                                               "duration_s": 0.3}],
                                  "modules": [], "record": str(tmp_path / "busy"), "output": str(tmp_path / "out2")}))
    done = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "holds files already (camera0" in done.stderr, done.stderr
    assert (tmp_path / "busy" / "camera0" / "colour.csv").read_text() == "keep me\n"
