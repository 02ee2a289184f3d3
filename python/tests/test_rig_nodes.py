"""Past one machine, on loopback: two nodes and a fuser as separate processes.

Node 2's clock runs 2.5 s ahead (simulated); the fuser must measure that over the control socket
and fuse both nodes' skeletons. Node 1 is killed (SIGKILL) and restarted: the fuser reports it lost,
keeps publishing from node 2, and takes node 1 back. A slow subscriber that never reads does not
stop the fuser, and its log loses no line. Every wait is bounded.
"""
import json
import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest

from rigsense import rig

BUILD = Path(os.environ.get("RIGSENSE_BUILD_DIR", Path(__file__).resolve().parents[2] / "build"))
RUNNER = BUILD / "src" / "apps" / "rigsense-runner"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(predicate, timeout_s, step_s=0.1):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(step_s)
    return predicate()


def status_of(control):
    try:
        return rig.control(control, "status", timeout_s=1.0)
    except TimeoutError:
        return None


def test_two_nodes_and_a_fuser_align_clocks_survive_a_node_restart(tmp_path):
    if not RUNNER.exists():
        pytest.skip(f"rigsense-runner not built at {RUNNER}")
    nodes = []
    for index, offset in ((1, 0.0), (2, 2.5)):
        publish, control = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
        config = tmp_path / f"node{index}.json"
        config.write_text(json.dumps({
            "mode": "node", "node": {"id": f"node{index}", "simulated_clock_offset_s": offset},
            "sources": [{"id": f"kinect{index}", "kind": "synthetic", "streams": ["skeleton"], "fps": 30,
                         "seed": index}],
            "modules": ["skeleton"], "publish": publish, "control": control,
            "output": str(tmp_path / f"node{index}_out")}))
        nodes.append({"id": f"node{index}", "publish": publish, "control": control, "config": config})
    fuser_publish, fuser_control = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
    fuser_config = tmp_path / "fuser.json"
    fuser_config.write_text(json.dumps({
        "mode": "fuse", "nodes": [{k: n[k] for k in ("id", "publish", "control")} for n in nodes],
        "fuse": {"node_timeout_s": 0.6, "clock_probe_every_s": 0.2},
        "publish": {"bind": fuser_publish, "high_water_mark": 20},
        "control": fuser_control, "output": str(tmp_path / "fuser_out"), "duration_s": 30}))

    def start(config):
        return subprocess.Popen([str(RUNNER), str(config), "--quiet"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)

    processes = [start(n["config"]) for n in nodes]
    fuser = start(fuser_config)
    import zmq
    slow = zmq.Context.instance().socket(zmq.SUB)  # subscribes and never reads
    slow.setsockopt(zmq.RCVHWM, 10)
    slow.setsockopt_string(zmq.SUBSCRIBE, "")
    slow.connect(fuser_publish)
    try:
        def both_fused():
            s = status_of(fuser_control)
            return s if s and sorted(s.get("last_fused_nodes", [])) == ["node1", "node2"] else None

        status = wait_for(both_fused, 15)
        assert status, f"the fuser never fused both nodes: {status_of(fuser_control)}"
        offsets = {k: v["clock_offset_s"] for k, v in status["nodes"].items()}
        assert abs(offsets["node1"]) < 0.02, offsets
        assert abs(offsets["node2"] - 2.5) < 0.02, offsets

        fused = []
        listener = rig.subscribe(fuser_publish, "/sensoryInterpretation/getBodyPose:o", timeout_s=3.0)
        for message in listener:
            if message["state"] == 1:
                fused.append(message)
            if len(fused) >= 5:
                break
        listener.close()
        assert len(fused) >= 5
        assert abs(fused[-1]["vector"][2] - 2.5) < 0.1  # shoulder centre 2.5 m in front (the synthetic person)

        processes[0].send_signal(signal.SIGKILL)
        processes[0].wait(timeout=10)
        lost = wait_for(lambda: (s := status_of(fuser_control)) and not s["nodes"]["node1"]["live"] and s, 5)
        assert lost, "the fuser did not notice node1 going away"
        assert any("node1 lost" in e for e in lost["events"])
        still = wait_for(lambda: (s := status_of(fuser_control)) and s["last_fused_nodes"] == ["node2"] and s, 5)
        assert still, "the fuser stopped fusing when node1 went away"

        processes[0] = start(nodes[0]["config"])
        back = wait_for(both_fused, 15)
        assert back, f"node1 never came back: {status_of(fuser_control)}"
        assert any("node1 live" in e for e in back["events"][-5:] + back["events"])
    finally:
        slow.close(0)
        for p in processes + [fuser]:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in processes + [fuser]:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
    assert fuser.returncode == 0, fuser.stderr.read()
    final = json.loads((tmp_path / "fuser_out" / "status.json").read_text())
    log = rig.read_log(tmp_path / "fuser_out" / "primitives.jsonl")
    assert len(log) == final["messages"] > 0  # clean SIGTERM: every published line is in the log
    events = [json.loads(line)["event"] for line in (tmp_path / "fuser_out" / "events.jsonl").read_text().splitlines()]
    assert any("signal" in e for e in events)
