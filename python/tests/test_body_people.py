"""Several people (issue 26 part 3): the person tracker and the child rule from Python, and a
session with two bodies per instant (a therapist beside the child) replayed by the runner."""
import json

import numpy as np
import pytest

from conftest import run_runner
from rigsense import body, geometry, rig, world

SEAT = ([-0.4, -1.0, 1.5], [0.4, 1.0, 2.5])


def upper_body_at(x, z, lift=0.0, shoulders_y=1.0):
    """An upper body (report 001 order) at (x, z), shoulders at `shoulders_y`, y up."""
    offsets = np.array([[0, 0, 0], [0, 0.25, 0], [-0.18, 0, 0], [-0.2, -0.28, 0], [-0.2, -0.5, 0], [-0.2, -0.58, 0],
                        [0.18, 0, 0], [0.2, -0.28, 0], [0.2, -0.5, 0], [0.2, -0.58, 0]], dtype=float)
    out = offsets + [x, shoulders_y, z]
    out[9, 1] += lift  # the right hand raised by `lift`
    return out


def test_tracker_keeps_ids_and_the_selector_finds_the_child_in_its_seat():
    tracker = body.PersonTracker(confirm_hits=2)
    selector = body.ChildSelector(seat_min=SEAT[0], seat_max=SEAT[1])
    child_ids = set()
    for k in range(40):
        t = k / 20
        child, therapist = upper_body_at(0.0, 2.0), upper_body_at(0.8 - 0.01 * k, 2.3)
        people = tracker.update(t, [therapist, child] if k % 2 else [child, therapist])
        if k == 0:
            assert people == []  # not confirmed yet
            continue
        assert [p.id for p in people] == [1, 2]
        child_id, rule = selector.update(t, people)
        assert rule == "seat"
        child_ids.add(child_id)
        chosen = next(p for p in people if p.id == child_id)
        assert abs(chosen.torso_in_world[0]) < 0.05
    assert child_ids == {1}
    with pytest.raises(ValueError, match="joints"):
        tracker.update(3.0, [np.zeros((20, 3))])
    with pytest.raises(ValueError):
        body.ChildSelector(seat_min=[0, 0, 0])


def test_world_state_holds_people_and_f7_lists_them_child_first():
    state = world.WorldState()
    child, therapist = upper_body_at(0.0, 2.0), upper_body_at(0.8, 2.3)
    state.set_people(1.0, [7, 3], [therapist, child], child_id=3)
    people = state.snapshot().people
    assert [(p["id"], p["is_child"]) for p in people] == [(7, False), (3, True)]
    faces = world.primitives.getFaces(state.snapshot())
    assert faces.success and len(faces.points) == 2
    np.testing.assert_allclose(faces.points[0], child[1])  # the child's head first
    np.testing.assert_allclose(faces.points[1], therapist[1])
    with pytest.raises(ValueError, match="joints_in_world"):
        state.set_people(1.1, [1, 2], [child])


def test_a_session_with_two_bodies_replays_with_the_child_as_f4(tmp_path):
    session = tmp_path / "two_people"
    rig_json = {"version": 1, "world_frame": "kinect0", "sensors": [{
        "id": "kinect0", "kind": "kinect_v1",
        "intrinsics": {"width": 640, "height": 480, "fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5},
        "world_from_sensor": {"R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 0]}}]}
    rig_path = tmp_path / "rig.json"
    rig_path.write_text(json.dumps(rig_json))
    with world.SessionWriter(str(session), geometry.load_rig(str(rig_path))) as writer:
        for k in range(60):
            t = k / 30
            # the child seated (head 1.25 m above the floor at y = 0), the therapist standing (1.75 m)
            child = upper_body_at(-0.1, 2.0, lift=0.1 * np.sin(t))
            therapist = upper_body_at(0.8, 2.3, shoulders_y=1.5)
            # the tracker's ids change halfway, and so does which body it lists first
            if k < 30:
                writer.add_skeleton("kinect0", t, child, True, 1, [(2, therapist)])
            else:
                writer.add_skeleton("kinect0", t, therapist, True, 20, [(21, child)])
    stream = world.open_session(str(session)).find("kinect0", "skeleton")
    assert len(stream) == 60 and [sorted(b) for b in stream.bodies[::30]] == [[1, 2], [20, 21]]
    np.testing.assert_allclose(stream.bodies[45][21], upper_body_at(-0.1, 2.0, lift=0.1 * np.sin(1.5)))
    log = run_runner({"modules": ["skeleton"], "people": {"seat": {"min": SEAT[0], "max": SEAT[1]}},
                      "sources": [{"id": "*", "kind": "replay", "uri": str(session), "realtime": False}]},
                     tmp_path, "replay")
    poses = [m for m in log if m["function"] == "getBodyPose" and m["state"] == 1]
    faces = [m for m in log if m["function"] == "getFaces" and m["state"] == 1]
    assert len(poses) == 60 and len(faces) == 60
    for m in poses:
        assert abs(m["vector"][3] + 0.1) < 1e-6 and abs(m["vector"][5] - 2.0) < 1e-6  # the child's head
    assert all(m["vector"][0] == 2 and abs(m["vector"][1] + 0.1) < 1e-6 for m in faces)

    # Per person, by the library's kernels: zones (x = 0 without a second Kinect) and posture
    people = rig.people_time_per_category(tmp_path / "replay", floor_y=0.0)
    assert len(people) == 2
    child = max(people, key=lambda k: people[k]["child_sets"])
    other = min(people, key=lambda k: people[k]["child_sets"])
    assert people[child]["child_sets"] == 60 and people[other]["child_sets"] == 0
    assert people[child]["frames"] == people[other]["frames"] == 60
    assert set(people[child]["zones"]) == {"x < 0"} and set(people[other]["zones"]) == {"x >= 0"}
    assert abs(people[child]["zones"]["x < 0"] - 59 / 30) < 1e-6  # 60 frames: 59 intervals of 1/30 s
    assert set(people[child]["posture"]) == {"sitting"}, people[child]["posture"]
    assert set(people[other]["posture"]) == {"standing"}, people[other]["posture"]
    report = rig.write_report(tmp_path / "replay", session, floor_y=0.0).read_text()
    assert "| person | child in sets |" in report and "pie_zones.png" in report


def test_a_tracked_skeleton_may_miss_joints_but_not_be_half_known(tmp_path):
    state = world.WorldState()
    joints = upper_body_at(0.0, 2.0)
    joints[4] = np.nan  # the left wrist hidden behind the therapist
    state.set_skeleton(1.0, joints)
    assert np.isnan(state.snapshot().skeleton_in_world[4]).all()
    with pytest.raises(ValueError, match="one finite joint"):
        state.set_skeleton(1.1, np.full((10, 3), np.nan))
    joints[5, 0] = np.inf
    with pytest.raises(ValueError, match="joint 5"):
        state.set_skeleton(1.2, joints)
