"""rigsense-runner's command line (issue 31): numbers are checked and named, and keygen prints the
key names the config reads, so a pasted pair turns CURVE on instead of being ignored; CURVE keys
need the clients' keys (or allow_any_client, warned of), and a plain-text remote bind is warned of."""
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


def _events(out):
    return [json.loads(line)["event"] for line in (out / "events.jsonl").read_text().splitlines()]


def test_keygen_prints_the_names_a_curve_bind_reads(tmp_path):
    def keygen():
        return json.loads(subprocess.run([str(runner_path()), "keygen"], capture_output=True, text=True,
                                         check=True).stdout)

    keys, client = keygen(), keygen()  # a pair for the server, one for its client
    assert sorted(keys) == ["server_public", "server_secret"] and all(len(v) == 40 for v in keys.values())
    config = tmp_path / "curve.json"

    def run(curve):
        config.write_text(json.dumps({
            "sources": [{"id": "kinect0", "kind": "synthetic", "streams": ["skeleton"], "duration_s": 0.5}],
            "modules": ["skeleton"], "publish": {"bind": f"tcp://127.0.0.1:{free_port()}", "curve": curve},
            "control": f"tcp://127.0.0.1:{free_port()}", "output": str(tmp_path / "out"), "overwrite_output": True}))
        return subprocess.run([str(runner_path()), str(config), "--quiet"], capture_output=True, text=True,
                              timeout=30)

    run_ok = run({**keys, "allowed_clients": [client["server_public"]]})
    assert run_ok.returncode == 0, run_ok.stderr
    assert not any("WARNING" in e for e in _events(tmp_path / "out"))
    # keys without allowed_clients: any client that knows the public key would be served; refused,
    # naming the key, unless allow_any_client, which runs with a WARNING event
    refused = run(keys)
    assert refused.returncode == 2, refused.stderr
    assert "no curve.allowed_clients" in refused.stderr and keys["server_public"] in refused.stderr, refused.stderr
    anyone = run({**keys, "allow_any_client": True})
    assert anyone.returncode == 0, anyone.stderr
    warnings = [e for e in _events(tmp_path / "out") if e.startswith("WARNING: publish uses CURVE without")]
    assert warnings and keys["server_public"] in warnings[0], _events(tmp_path / "out")


def test_a_remote_bind_in_plain_text_is_warned_of_in_the_events_and_the_status(tmp_path):
    """allow_plaintext on a bind beyond loopback (here every interface; the test talks over
    loopback only) runs, with a WARNING event for each such socket in events.jsonl and status.json."""
    publish, control = free_port(), free_port()
    out = tmp_path / "out"
    config = tmp_path / "plain.json"
    config.write_text(json.dumps({
        "sources": [{"id": "kinect0", "kind": "synthetic", "streams": ["skeleton"], "duration_s": 0.5}],
        "modules": ["skeleton"], "output": str(out),
        "publish": {"bind": f"tcp://0.0.0.0:{publish}", "allow_remote": True, "allow_plaintext": True},
        "control": {"bind": f"tcp://0.0.0.0:{control}", "allow_remote": True, "allow_plaintext": True}}))
    run = subprocess.run([str(runner_path()), str(config), "--quiet"], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stderr
    expected = [f"WARNING: publish binds tcp://0.0.0.0:{publish} in plain text (allow_plaintext): anyone on "
                "that network can read every message",
                f"WARNING: control binds tcp://0.0.0.0:{control} in plain text (allow_plaintext): anyone on "
                "that network can read and command the rig"]
    events = _events(out)
    status_events = json.loads((out / "status.json").read_text())["events"]
    for warning in expected:
        assert warning in events, events
        assert warning in status_events, status_events
    # the same run on loopback warns of nothing
    config.write_text(json.dumps({
        "sources": [{"id": "kinect0", "kind": "synthetic", "streams": ["skeleton"], "duration_s": 0.5}],
        "modules": ["skeleton"], "output": str(out), "overwrite_output": True,
        "publish": f"tcp://127.0.0.1:{free_port()}", "control": f"tcp://127.0.0.1:{free_port()}"}))
    run = subprocess.run([str(runner_path()), str(config), "--quiet"], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stderr
    assert not any("WARNING" in e for e in _events(out)), _events(out)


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
    assert not (tmp_path / "rec").exists()  # no empty session left there to refuse the next recording
    # a folder that holds someone's files is not recorded into (its index files would be replaced)
    (tmp_path / "busy" / "camera0").mkdir(parents=True)
    (tmp_path / "busy" / "camera0" / "colour.csv").write_text("keep me\n")
    config.write_text(json.dumps({"sources": [{"id": "camera0", "kind": "synthetic", "streams": ["colour"],
                                               "duration_s": 0.3}],
                                  "modules": [], "record": str(tmp_path / "busy"), "output": str(tmp_path / "out2")}))
    done = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "holds files already (camera0" in done.stderr, done.stderr
    assert (tmp_path / "busy" / "camera0" / "colour.csv").read_text() == "keep me\n"
