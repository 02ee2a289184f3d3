"""Past one machine, on loopback: two nodes and a fuser as separate processes.

Node 2's clock runs 2.5 s ahead (simulated); the fuser must measure that over the control socket
and fuse both nodes' skeletons. Node 1 is killed (SIGKILL) and restarted: the fuser reports it lost,
keeps publishing from node 2, and takes node 1 back. A slow subscriber that never reads does not
stop the fuser, and its log loses no line. Every wait is bounded.
"""
import json
import signal
import subprocess
import time

import numpy as np

from conftest import free_port, runner_path, stop_processes
from rigsense import rig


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


def write_node(tmp_path, index, node=None, source=None):
    """node<index>.json: a node whose synthetic Kinect sends skeletons; `node` and `source` add to
    its node and source objects. Returns its id, endpoints and config path."""
    publish, control = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
    config = tmp_path / f"node{index}.json"
    config.write_text(json.dumps({
        "mode": "node", "node": {"id": f"node{index}", **(node or {})},
        "sources": [{"id": f"kinect{index}", "kind": "synthetic", "streams": ["skeleton"], "fps": 30,
                     "seed": index, **(source or {})}],
        "modules": ["skeleton"], "publish": publish, "control": control,
        "output": str(tmp_path / f"node{index}_out")}))
    return {"id": f"node{index}", "publish": publish, "control": control, "config": config}


def start(runner, config):
    return subprocess.Popen([str(runner), str(config), "--quiet"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


def test_two_nodes_and_a_fuser_align_clocks_survive_a_node_restart(tmp_path):
    runner = runner_path()
    nodes = [write_node(tmp_path, index, node={"simulated_clock_offset_s": offset})
             for index, offset in ((1, 0.0), (2, 2.5))]
    fuser_publish, fuser_control = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
    fuser_config = tmp_path / "fuser.json"
    fuser_config.write_text(json.dumps({
        "mode": "fuse", "nodes": [{k: n[k] for k in ("id", "publish", "control")} for n in nodes],
        "fuse": {"node_timeout_s": 0.6, "clock_probe_every_s": 0.2},
        "publish": {"bind": fuser_publish, "high_water_mark": 20},
        "control": fuser_control, "output": str(tmp_path / "fuser_out"), "duration_s": 30}))

    processes = [start(runner, n["config"]) for n in nodes]
    fuser = start(runner, fuser_config)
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

        processes[0] = start(runner, nodes[0]["config"])
        back = wait_for(both_fused, 15)
        assert back, f"node1 never came back: {status_of(fuser_control)}"
        assert any("node1 live" in e for e in back["events"][-5:] + back["events"])
    finally:
        slow.close(0)
        stop_processes(processes + [fuser])
    assert fuser.returncode == 0, fuser.stderr.read()
    final = json.loads((tmp_path / "fuser_out" / "status.json").read_text())
    log = rig.read_log(tmp_path / "fuser_out" / "primitives.jsonl")
    assert len(log) == final["messages"] > 0  # clean SIGTERM: every published line is in the log
    events = [json.loads(line)["event"] for line in (tmp_path / "fuser_out" / "events.jsonl").read_text().splitlines()]
    assert any("signal" in e for e in events)


def test_nodes_send_everyone_and_the_fuser_tracks_people_across_nodes(tmp_path):
    """Two nodes, each seeing the walking child and a seated adult (synthetic, people 2): every node
    sends its people; the fuser fuses them into two people with ids that hold, the child is the
    walking one, and its getBodyPose is the child's. A node that dies changes no id."""
    runner = runner_path()
    nodes = [write_node(tmp_path, index, source={"people": 2}) for index in (1, 2)]
    fuser_publish, fuser_control = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
    fuser_config = tmp_path / "fuser.json"
    fuser_config.write_text(json.dumps({
        "mode": "fuse", "nodes": [{k: n[k] for k in ("id", "publish", "control")} for n in nodes],
        "fuse": {"node_timeout_s": 0.6, "clock_probe_every_s": 0.2},
        "publish": fuser_publish, "control": fuser_control, "output": str(tmp_path / "fuser_out"),
        "duration_s": 30}))

    def people_messages(count):
        listener = rig.subscribe(fuser_publish, "/rigsense/people:o", timeout_s=3.0)
        out = []
        for message in listener:
            if message["state"] == 1:
                out.append(message)
            if len(out) >= count:
                break
        listener.close()
        return out

    def people_of(message):  # id -> (is_child, shoulder centre)
        return {p["id"]: (p["is_child"], p["torso_in_world"]) for p in rig.people_of(message)}

    processes = [start(runner, n["config"]) for n in nodes]
    fuser = start(runner, fuser_config)
    try:
        node_message = next(iter(rig.subscribe(nodes[0]["publish"], "/rigsense/node/node1/people", timeout_s=5.0)))
        assert node_message["vector"][0] == 2 and len(node_message["vector"]) == 1 + 2 * 32, node_message

        both = wait_for(lambda: (s := status_of(fuser_control)) and
                        sorted(s.get("last_fused_nodes", [])) == ["node1", "node2"] and s, 15)
        assert both, f"the fuser never fused both nodes: {status_of(fuser_control)}"
        messages = people_messages(20)
        assert len(messages) == 20
        ids = {frozenset(people_of(m)) for m in messages}
        assert len(ids) == 1 and len(next(iter(ids))) == 2, f"the fused people's ids moved: {ids}"
        for m in messages:
            people = people_of(m)
            children = [pid for pid, (child, _) in people.items() if child == 1]
            assert len(children) == 1, people
            shoulders = np.array(people[children[0]][1])
            assert abs(shoulders[1] - 0.5) < 0.05 and abs(shoulders[2] - 2.5) < 0.05, shoulders  # the walker
            adult = np.array(next(s for pid, (c, s) in people.items() if c == 0))
            assert abs(adult[0] - 1.9) < 0.1 and abs(adult[2] - 2.6) < 0.05, adult
        status = status_of(fuser_control)
        assert status["people"]["people"] == "2" and status["people"]["child"].startswith("person "), status
        pose = next(m for m in rig.subscribe(fuser_publish, "/sensoryInterpretation/getBodyPose:o", timeout_s=3.0)
                    if m["state"] == 1)
        assert abs(pose["vector"][1] - 0.5) < 0.05 and abs(pose["vector"][2] - 2.5) < 0.05, pose  # the child's

        processes[0].send_signal(signal.SIGKILL)
        processes[0].wait(timeout=10)
        still = wait_for(lambda: (s := status_of(fuser_control)) and s["last_fused_nodes"] == ["node2"] and s, 5)
        assert still, "the fuser stopped when node1 went away"
        after = {frozenset(people_of(m)) for m in people_messages(10)}
        assert after == ids, f"losing a node changed the people's ids: {ids} -> {after}"
    finally:
        stop_processes(processes + [fuser])
    assert fuser.returncode == 0, fuser.stderr.read()


def test_a_node_result_stamped_an_hour_ahead_is_refused_and_the_fuser_goes_on(tmp_path):
    """A forged or clock-jumped node message an hour in the future once held back every other
    node's results (the fuser fuses within tolerance of the newest) while status said all live.
    Now it is refused, counted per node, said in an event, and the real node is fused on."""
    runner = runner_path()
    import threading
    import zmq
    real = write_node(tmp_path, 1)
    real_publish, real_control = real["publish"], real["control"]
    # The forger: a clock that answers honestly, and people messages stamped an hour ahead.
    fake_publish, fake_control = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
    context = zmq.Context.instance()
    clock, pub = context.socket(zmq.REP), context.socket(zmq.PUB)
    clock.bind(fake_control)
    pub.bind(fake_publish)
    stop = threading.Event()

    def forger():
        poller = zmq.Poller()
        poller.register(clock, zmq.POLLIN)
        sequence = 0
        while not stop.is_set():
            if poller.poll(20):
                clock.recv()
                now = time.time()
                clock.send_string(json.dumps({"ok": True, "t_receive_s": now, "t_send_s": now}))
            sequence += 1
            person = [7, 0] + [0.0, 0.5, 2.0] * 10
            message = {"topic": "/rigsense/node/forger/people", "function": "people", "timestamp_s": time.time() + 3600,
                       "vector": [1] + person, "state": 1, "source": "forger", "seq": sequence,
                       "published_s": time.time()}
            pub.send_multipart([message["topic"].encode(), json.dumps(message).encode()])

    thread = threading.Thread(target=forger, daemon=True)
    thread.start()
    fuser_publish, fuser_control = f"tcp://127.0.0.1:{free_port()}", f"tcp://127.0.0.1:{free_port()}"
    fuser_config = tmp_path / "fuser.json"
    fuser_config.write_text(json.dumps({
        "mode": "fuse", "nodes": [{"id": "node1", "publish": real_publish, "control": real_control},
                                  {"id": "forger", "publish": fake_publish, "control": fake_control}],
        "fuse": {"node_timeout_s": 0.6, "clock_probe_every_s": 0.2},
        "publish": fuser_publish, "control": fuser_control, "output": str(tmp_path / "fuser_out"),
        "duration_s": 30}))
    processes = [start(runner, c) for c in (real["config"], fuser_config)]
    try:
        def refused_and_fusing():
            s = status_of(fuser_control)
            return s if s and s["nodes"]["forger"]["future_messages"] > 10 and s["last_fused_nodes"] == ["node1"] \
                and s["nodes"]["forger"]["clock_offset_s"] is not None else None

        status = wait_for(refused_and_fusing, 15)
        assert status, f"the fuser did not refuse the forged stamps and fuse node1: {status_of(fuser_control)}"
        assert any("forger: people stamped" in e and "ahead of this clock, refused" in e for e in status["events"]), \
            status["events"]
        # live by what it has taken: the forger's messages are refused from the first clock probe on,
        # so it goes lost once its last message before that is older than node_timeout_s
        forger_lost = wait_for(lambda: (lambda s: s if s and s["nodes"]["forger"]["live"] is False
                                        and s["nodes"]["node1"]["live"] is True else None)(status_of(fuser_control)), 10)
        assert forger_lost, status_of(fuser_control)["nodes"]
        listener = rig.subscribe(fuser_publish, "/sensoryInterpretation/getBodyPose:o", timeout_s=3.0)
        fused = next((m for m in listener if m["state"] == 1), None)
        listener.close()
        assert fused is not None and abs(fused["vector"][2] - 2.5) < 0.1, fused  # node1's person, published now
        assert abs(fused["timestamp_s"] - time.time()) < 5, fused
    finally:
        stop.set()
        thread.join(timeout=5)
        clock.close(0)
        pub.close(0)
        stop_processes(processes)
