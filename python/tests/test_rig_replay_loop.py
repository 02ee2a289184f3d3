"""A replay source with "loop": true plays its session again from the start at the end, with the
times moved on by the session's length, until the run's duration: the bundled 2 s session at 5 fps,
flat out for 2 s of wall time, gives laps of 10 frame sets, 0.2 s apart throughout."""
from pathlib import Path

import numpy as np
from conftest import run_runner

SESSION = Path(__file__).resolve().parents[2] / "examples" / "sessions" / "sim-2s-seed1"


def test_a_looped_replay_goes_on_past_the_sessions_end_with_time_moving_on(tmp_path):
    config = {"sources": [{"id": "*", "kind": "replay", "uri": str(SESSION), "realtime": False, "loop": True}],
              "modules": ["skeleton"], "duration_s": 2.0}
    messages = run_runner(config, tmp_path)
    times = np.array([m["timestamp_s"] for m in messages if m["function"] == "getBodyPose"])
    assert len(times) >= 30, f"{len(times)} sets: fewer than three laps of the 10-set session"
    assert np.allclose(np.diff(times), 0.2, atol=1e-6), np.diff(times)[:30]
    # the skeleton each lap holds is the session's own: the first set of every lap is the same person
    poses = [m for m in messages if m["function"] == "getBodyPose" and m["state"] == 1]
    by_place = {}
    for m in poses:
        by_place.setdefault(round(m["timestamp_s"] / 0.2) % 10, []).append(np.asarray(m["vector"]))
    spread = max(np.abs(np.array(v) - v[0]).max() for v in by_place.values() if len(v) > 1)
    assert spread < 0.05, f"the same frame of two laps differs by {spread:.3f} m"
