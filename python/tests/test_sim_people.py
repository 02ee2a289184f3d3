"""The simulator's two-person sessions (a therapist beside the child, docs/world.md) and their
scoring (rigsense.score_people): a short session replayed by the runner keeps two identities while
the Kinect's body ids change, and picks the child; the one-person default is unchanged."""
import filecmp
import json

import numpy as np
import pytest

from rigsense import rig
from rigsense.sim import simulate, therapist
from rigsense.sim import scenario
from rigsense.world import open_session


def _same_tree(a, b):
    compared = filecmp.dircmp(a, b)
    assert not compared.left_only and not compared.right_only and not compared.diff_files, \
        (compared.left_only, compared.right_only, compared.diff_files)
    for sub in compared.subdirs:
        _same_tree(a / sub, b / sub)


def test_one_person_is_the_default_and_unchanged(tmp_path):
    simulate(tmp_path / "default", seconds=1.0, seed=3, fps=5)
    simulate(tmp_path / "one", seconds=1.0, seed=3, fps=5, people=1)
    _same_tree(tmp_path / "default", tmp_path / "one")
    session = open_session(str(tmp_path / "one"))
    assert session.find_log("ground_truth/people") is None
    bodies = session.find("kinect0", "skeleton").bodies
    assert len(bodies) == 5 and all(len(b) == 1 for b in bodies)
    with pytest.raises(ValueError, match="people"):
        simulate(tmp_path / "three", seconds=1.0, people=3)


def test_the_therapist_occludes_the_child_and_is_hidden_behind_it():
    """The script's occlusions from the front Kinect (at the world origin): leaning across in front
    of the child (16-19 s) hides the child's torso; walking behind it (about 10.7 s) hides hers."""
    origin = np.zeros(3)

    def hidden_at(t):
        child = scenario.state_at(t)
        adult = therapist.state_at(t, child.head_centre)
        return (therapist.hidden(therapist.occluded(origin, child.joints, therapist.therapist_volumes(adult))),
                therapist.hidden(therapist.occluded(origin, adult.joints, therapist.child_volumes(child.joints))))

    assert hidden_at(1.0) == (False, False)
    assert hidden_at(17.5) == (True, False)
    assert hidden_at(10.73) == (False, True)
    # Seated 0.6-0.8 m beside the child.
    child, adult = scenario.state_at(1.0), therapist.state_at(1.0, scenario.state_at(1.0).head_centre)
    assert 0.6 <= np.linalg.norm((adult.joints[0] - child.joints[0])[[0, 2]]) <= 0.8


def test_the_selected_camera_truth_is_one_that_sees_the_childs_face(tmp_path):
    """Leaning across (16.7-18.3 s of the script) her head hides the child's face from camera0, the
    most frontal one: the truth is then the most frontal camera that sees the face; without her
    face drawn nothing is hidden. A one-person session has no hidden-face columns."""
    simulate(tmp_path / "two", seconds=0.6, seed=1, fps=5, people=2)
    log = open_session(str(tmp_path / "two")).find_log("ground_truth/selectedCamera")
    assert log.columns[-3:] == [f"child_face_hidden_camera{k}" for k in range(3)]
    from rigsense.sim import ground_truth
    child = scenario.state_at(17.5)
    angles = scenario.frontal_angles_deg(child)
    assert int(np.argmin(angles)) == 0
    cols, values = ground_truth.rows(child, [True, False, False])["selectedCamera"]
    assert values[0] == 1 + int(np.argmin(angles[1:])) and values[-3:] == [1.0, 0.0, 0.0]
    assert ground_truth.rows(child, [False, False, False])["selectedCamera"][1][0] == 0
    assert len(ground_truth.rows(child)["selectedCamera"][0]) == 5


def test_two_person_session_replayed_by_the_runner(tmp_path):
    """12 s at 2.5 fps: the therapist leans in (2.5-5.8 s), stands up and walks behind the child
    (8.5-12 s), where the Kinect loses her and finds her again under a new body id. The runner's
    person tracker keeps two identities, and picks the child (people.seat around the child's seat)."""
    from conftest import run_runner
    from rigsense.score_people import score_people
    from rigsense.sim.scenario import ROBOT_HEAD, pupil_distance_m

    session_dir = tmp_path / "two"
    simulate(session_dir, seconds=12.0, seed=2, fps=2.5, people=2)
    session = open_session(str(session_dir))
    stream = session.find("kinect0", "skeleton")
    sdk_ids = {i for instant in stream.bodies for i in instant}
    assert len(stream.bodies) == 30 and max(len(b) for b in stream.bodies) == 2
    assert len(sdk_ids) >= 3   # the therapist's body id changed after she was hidden
    gt = session.find_log("ground_truth/people")
    columns = list(gt.columns)
    assert "child_torso_x_m" in columns and "therapist_head_z_m" in columns
    assert np.min(np.asarray(gt.values)[:, columns.index("therapist_kinect0_body_id")]) == -1

    # rigsense.score's kernels on the child's body (the body nearest the true child in each instant).
    from rigsense.score import _score_skeleton, _Truth
    truth = {s.name[len("ground_truth/"):]: _Truth(s) for s in session.streams
             if s.kind == "log" and s.name.startswith("ground_truth/")}
    scored, kernels = {}, {}
    _score_skeleton(session, truth, scored, kernels, None)
    assert "skeleton_bodies" in kernels and 25 <= scored["skeleton_frames"] <= 30
    assert scored["body_joint_error_mm_median"] < 25.0 and scored["arm_angle_error_deg_median"] < 5.0, scored

    config = {"sources": [{"id": "*", "kind": "replay", "uri": str(session_dir)}], "modules": ["skeleton"],
              "robot_head": [float(v) for v in ROBOT_HEAD], "pupil_distance_m": pupil_distance_m(),
              "people": {"seat": {"min": [-0.20, -0.30, 0.70], "max": [0.30, 0.50, 1.15]}}}
    messages = run_runner(config, tmp_path, "two-run", timeout_s=120)
    people = [m for m in messages if m["function"] == "people" and m["state"] == 1]
    ids = {p["id"] for m in people for p in rig.people_of(m)}
    assert len(people) >= 25 and len(ids) == 2, ids
    metrics = score_people(session_dir, tmp_path / "two-run")
    assert metrics["child_picked_fraction"] >= 0.9, metrics
    assert metrics["child_identity_switches"] == 0 and metrics["therapist_identity_switches"] == 0, metrics
    assert metrics["primitives"]["getBodyPose"]["value"] < 50.0   # mm, median over the child's joints
    json.dumps(metrics)  # JSON-ready
