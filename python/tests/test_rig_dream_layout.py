"""The runner in DREAM's layout (issue 27 part 2; docs/primitives.md): the bundled session replayed
with "primitive_layout": "dream" publishes only /sensoryAnalysis/<name>:o ports with valid results
in millimetres, and dream_log.csv holds one sensoryInterpretationLogger line per message."""
import re

from conftest import ROOT, run_runner
from rigsense import rig

SESSION = ROOT / "examples" / "sessions" / "sim-2s-seed1"


def test_a_replay_in_dreams_layout(tmp_path):
    rigsense_layout = run_runner({"sources": [{"id": "*", "kind": "replay", "uri": str(SESSION), "realtime": False}],
                                  "modules": ["skeleton"]}, tmp_path, "rigsense")
    dream = run_runner({"sources": [{"id": "*", "kind": "replay", "uri": str(SESSION), "realtime": False}],
                        "modules": ["skeleton"], "primitive_layout": "dream", "dream": {"child_voice_label": 1}},
                       tmp_path, "dream")
    topics = {m["topic"] for m in dream}
    assert all(t.startswith("/sensoryAnalysis/") or t == "/rigsense/people:o" for t in topics), topics
    assert all(m["state"] == 1 for m in dream if m["topic"].startswith("/sensoryAnalysis/"))
    poses = [m for m in dream if m["topic"] == "/sensoryAnalysis/getBodyPose:o"]
    ours = [m for m in rigsense_layout if m["topic"] == "/sensoryInterpretation/getBodyPose:o" and m["state"] == 1]
    assert poses and len(poses) == len(ours)
    for d, r in zip(poses, ours):  # millimetres, x and y the other way (Kinect0's colour camera)
        assert d["timestamp_s"] == r["timestamp_s"]
        for k in range(30):
            sign = 1 if k % 3 == 2 else -1
            assert abs(d["vector"][k] - sign * 1000 * r["vector"][k]) < 1e-6
    gaze = [m for m in dream if m["topic"] == "/sensoryAnalysis/checkMutualGaze:o"]
    assert gaze and all(m["vector"][0] in (-1, 0, 1) for m in gaze)  # sent every set, -1 without a gaze
    lines = (tmp_path / "dream" / "dream_log.csv").read_text().splitlines()
    assert len(lines) == len([m for m in dream if m["topic"].startswith("/sensoryAnalysis/")])
    assert all(re.fullmatch(r"[A-Za-z/]+:i;\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3};.*", line) for line in lines), lines[:3]
    assert any(line.startswith("getBodyPose:i;") for line in lines)
