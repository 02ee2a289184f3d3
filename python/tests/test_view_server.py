"""`python -m rigsense.view` without a browser: its /state.json during a replay (here of a CURVE
runner, the view holding the client keys), what it serves and refuses, and its command line."""
import json
import subprocess
import sys
import time
import urllib.error
import urllib.request

import pytest

from conftest import ROOT, free_port, runner_path, stop_processes

SESSION = ROOT / "examples" / "sessions" / "sim-2s-seed1"
SENSORS = sorted(s["id"] for s in json.loads((SESSION / "rig.json").read_text())["sensors"])


def get(url: str):
    with urllib.request.urlopen(url, timeout=5) as answer:
        return answer.status, answer.headers.get("Content-Type"), answer.read()


def test_state_of_a_curve_runner_and_the_files_served(tmp_path):
    zmq = pytest.importorskip("zmq")
    runner = runner_path()
    server = json.loads(subprocess.run([str(runner), "keygen"], capture_output=True, text=True, check=True).stdout)
    client_public, client_secret = (k.decode() for k in zmq.curve_keypair())
    publish, control, port = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}", free_port()
    keys = tmp_path / "keys.json"
    keys.write_text(json.dumps({"server_public": server["server_public"], "client_public": client_public,
                                "client_secret": client_secret}))
    config = {"sources": [{"id": "*", "kind": "replay", "uri": str(SESSION), "speed": 0.5}],
              "publish": {"bind": publish, "curve": {**server, "allowed_clients": [client_public]}}, "preview": {"fps": 4, "max_width": 200}}
    (tmp_path / "run.json").write_text(json.dumps(config))
    view = subprocess.Popen([sys.executable, "-m", "rigsense.view", "--connect", publish, "--port", str(port),
                             "--curve", str(keys)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    processes = [view]
    try:
        assert view.stdout.readline().startswith(f"rigsense.view: http://127.0.0.1:{port}/")
        base = f"http://127.0.0.1:{port}"
        state = json.loads(get(base + "/state.json")[2])
        assert state["runner"]["state"] == "waiting" and state["frames"] == {}
        processes.append(subprocess.Popen([str(runner), str(tmp_path / "run.json"), "--output", str(tmp_path / "out"),
                                           "--quiet", "--control", control], stderr=subprocess.DEVNULL))
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            state = json.loads(get(base + "/state.json")[2])
            if sorted(state["frames"]) == SENSORS and state["scene"] and len(state["primitives"]) >= 27:
                break
            time.sleep(0.2)
        assert state["runner"]["state"] == "connected", state["runner"]
        assert sorted(state["frames"]) == SENSORS, state["frames"].keys()
        for sensor, frame in state["frames"].items():
            assert frame["header"]["sensor"] == sensor and frame["header"]["width"] <= 200
            assert "jpeg_base64" not in frame  # /state.json leaves the images out
        assert "/sensoryInterpretation/getBodyPose:o" in state["primitives"]
        assert sorted(s["id"] for s in state["scene"]["rig"]["sensors"]) == SENSORS
        stop_processes(processes[1:])
        time.sleep(2.5)  # past --lost-after (2 s)
        runner_state = json.loads(get(base + "/state.json")[2])["runner"]
        assert runner_state["state"] == "lost" and runner_state["losses"] == 1, runner_state

        status, kind, body = get(base + "/")
        assert status == 200 and kind.startswith("text/html") and b"view-state" in body
        assert get(base + "/page/view.js")[1] == "text/javascript"
        for path in ("/page/../view.py", "/page/%2e%2e/view.py", "/vendor/three/../../../../etc/passwd", "/nothing"):
            with pytest.raises(urllib.error.HTTPError) as refused:
                get(base + path)
            assert refused.value.code == 404, path
    finally:
        stop_processes(processes)


def test_a_remote_host_needs_allow_remote():
    done = subprocess.run([sys.executable, "-m", "rigsense.view", "--host", "0.0.0.0", "--port", "0"],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2
    assert "not loopback: add --allow-remote" in done.stderr


def test_a_bad_endpoint_is_said():
    done = subprocess.run([sys.executable, "-m", "rigsense.view", "--connect", "localhost:5560", "--port", "0"],
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2
    assert "endpoint: must be a ZeroMQ endpoint" in done.stderr
