"""parallel_modules (docs/runner.md, "Module lanes"): the face modules on a thread of their own
beside the others give, set by set, the primitives of the modules run one after the other. A
simulated two-person session (the child and a therapist, the seat rule) replayed flat out, every
module the rig runs, once each way; every message equal but for its wall-clock fields."""
import json
import subprocess
import sys

from conftest import run_runner, runner_path

MODULES = ["camera_selection", "gaze", "body_pose", "skeleton", "sound", "objects"]
SEAT = {"min": [-0.20, -0.30, 0.70], "max": [0.30, 0.50, 1.15]}


def normalised(messages):
    return [json.dumps({k: v for k, v in m.items() if k not in ("latency_ms", "published_s")}, sort_keys=True)
            for m in messages]


def test_two_lanes_publish_what_one_lane_publishes(tmp_path):
    runner_path()
    session = tmp_path / "session"
    subprocess.run([sys.executable, "-m", "rigsense.sim", "--out", str(session), "--seconds", "2", "--fps", "10",
                    "--people", "2", "--seed", "4"], check=True, capture_output=True, timeout=120)
    from rigsense.sim.scenario import ROBOT_HEAD, pupil_distance_m
    base = {"sources": [{"id": "*", "kind": "replay", "uri": str(session)}], "modules": MODULES,
            "robot_head": [float(v) for v in ROBOT_HEAD], "pupil_distance_m": pupil_distance_m(),
            "people": {"seat": SEAT},
            # the network in the set: beside it (a live rig's default) its bodies join whichever
            # set comes after they are done, which is the machine's timing, not the lanes'
            "body_pose": {"every": 2, "background": False}}
    one = run_runner(dict(base, parallel_modules=False), tmp_path, "one")
    two = run_runner(dict(base, parallel_modules=True), tmp_path, "two")
    assert len(one) > 20 * 25 * 0.9
    functions = {m["function"] for m in one if m.get("state") == 1}
    # the lanes' entries are live: faces, gaze and bodies
    assert {"getEyeGaze", "getBodyPose", "selectedCamera"} <= functions, sorted(functions)
    a, b = normalised(one), normalised(two)
    assert len(a) == len(b)
    differing = [i for i, (x, y) in enumerate(zip(a, b)) if x != y]
    assert not differing, f"{len(differing)} of {len(a)} messages differ, the first: {a[differing[0]]} against {b[differing[0]]}"
    status = json.loads((tmp_path / "two" / "status.json").read_text())
    assert set(MODULES) <= set(status["module_ms"]), status["module_ms"].keys()


def test_parallel_modules_must_be_a_boolean(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"sources": [{"id": "s", "kind": "synthetic"}], "parallel_modules": "yes"}))
    done = subprocess.run([str(runner_path()), str(path), "--output", str(tmp_path / "out")], capture_output=True,
                          text=True, timeout=30)
    assert done.returncode != 0
    assert "parallel_modules" in done.stderr, done.stderr
