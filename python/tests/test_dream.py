"""rigsense.dream: DREAM dataset session files read, written, validated, round-tripped and reported.

The schema is the dataset's own (../shared/data/dream/dataset/dream.1.1.json), checked with
python3-jsonschema; the round trip uses the simulator's session (4 s at 25 Hz) and the bundled
examples/sessions/sim-2s-seed1.
"""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, data_path

from rigsense import dream, world

EXAMPLE = ROOT / "examples" / "sessions" / "sim-2s-seed1"


def schema(version="1.1"):
    return json.loads(data_path(f"dream/dataset/dream.{version}.json").read_text())


def validate(path, version="1.1"):
    jsonschema = pytest.importorskip("jsonschema", reason="python3-jsonschema (scripts/packages.txt) not installed")
    jsonschema.validate(json.loads(Path(path).read_text()), schema(version))


def synthetic(n=50, rate=25.0, seed=0, metadata=None):
    rng = np.random.default_rng(seed)
    base = np.array([[0, .15, 1], [0, .4, 1], [-.15, .15, 1], [-.2, -.1, 1], [-.2, -.3, .95], [-.2, -.35, .93],
                     [.15, .15, 1], [.2, -.1, 1], [.2, -.3, .95], [.2, -.35, .93]])
    joints = base[None] + rng.normal(0, 0.01, (n, 10, 3))
    head = np.tile([0.0, -0.3, -1.0], (n, 1)) + rng.normal(0, 0.05, (n, 3))
    head /= np.linalg.norm(head, axis=1, keepdims=True)
    skeleton = {name: joints[:, k] for k, name in enumerate(dream._DREAM_OF_RIGSENSE)}
    return dream.DreamSession(rate, skeleton, head, head[::-1].copy(),
                              metadata=metadata if metadata is not None
                              else {"participant": {"id": 7}, "condition": "RET", "task": "TT"})


def document(n=3):
    """A minimal valid dream.1.1 document (lists of numbers) to break in the bad-input tests."""
    doc = {"$id": "x.json", "condition": "RET", "task": "TT", "participant": {"id": 1}, "frame_rate": 25.0,
           "skeleton": {j: {"x": [1.0] * n, "y": [2.0] * n, "z": [1000.0] * n, "confidence": [1.0] * n}
                        for j in dream.JOINTS},
           "head_gaze": {"rx": [0.0] * n, "ry": [0.0] * n, "rz": [-1.0] * n},
           "eye_gaze": {"rx": [0.0] * n, "ry": [0.0] * n, "rz": [-1.0] * n}}
    return doc


def write_doc(tmp_path, doc, name="s.json"):
    path = tmp_path / name
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return path


# --- reading and writing ------------------------------------------------------------------------

def test_write_validates_and_reads_back_in_metres(tmp_path):
    session = synthetic()
    path = dream.write(session, tmp_path / "a.json", {"date": "2017-03-01T10:00:00Z",
                                                      "participant": {"id": 7, "gender": "male", "ageInMonths": 50}})
    validate(path)
    doc = json.loads(path.read_text())
    assert doc["$id"] == "a.json" and doc["$schema"] == dream.SCHEMA_1_1_ID
    # Millimetres in the file, metres in the object.
    assert abs(doc["skeleton"]["head"]["z"][0] - 1000 * session.skeleton["head"][0, 2]) < 0.01
    back = dream.read(path)
    assert back.frame_rate == 25.0 and len(back) == 50
    np.testing.assert_allclose(back.joints(), session.joints(), atol=1e-5)
    np.testing.assert_allclose(back.head_gaze, session.head_gaze, atol=1e-6)
    np.testing.assert_allclose(back.times_s, np.arange(50) / 25.0)
    assert back.participant == {"id": 7, "gender": "male", "ageInMonths": 50}
    assert back.date == "2017-03-01T10:00:00Z" and back.condition == "RET" and back.task == "TT"
    assert back.id == "a.json" and back.issues == []


def test_the_file_frame_is_kinect0s_colour_camera_unless_told(tmp_path):
    session = synthetic(5)
    path = dream.write(session, tmp_path / "dream.json")
    doc = json.loads(path.read_text())
    head, gaze = session.skeleton["head"][0], session.head_gaze[0]
    # DREAM's frame: x right, y down (Kinect0's colour camera) = diag(-1, -1, 1) of rigsense's world, mm.
    assert np.allclose([doc["skeleton"]["head"][a][0] for a in "xyz"], [-1000 * head[0], -1000 * head[1], 1000 * head[2]], atol=0.01)
    assert np.allclose([doc["head_gaze"][a][0] for a in ("rx", "ry", "rz")], [-gaze[0], -gaze[1], gaze[2]], atol=1e-6)
    world_doc = json.loads(dream.write(session, tmp_path / "world.json", frame="world").read_text())
    assert np.allclose([world_doc["skeleton"]["head"][a][0] for a in "xyz"], 1000 * head, atol=0.01)
    np.testing.assert_allclose(dream.read(tmp_path / "world.json", frame="world").joints(), session.joints(), atol=1e-5)
    np.testing.assert_allclose(dream.read(path).joints(), session.joints(), atol=1e-5)
    flipped = dream.read(tmp_path / "world.json")          # read in the other frame: x, y negated
    np.testing.assert_allclose(flipped.joints(), session.joints() * [-1, -1, 1], atol=1e-5)
    # An imported folder exports to the axes it came from.
    folder = dream.to_rigsense_session(tmp_path / "world.json", tmp_path / "imp", frame="world")
    again = json.loads(dream.write(folder, tmp_path / "again.json").read_text())
    assert again["skeleton"]["head"]["x"] == world_doc["skeleton"]["head"]["x"]
    with pytest.raises(ValueError, match="frame"):
        dream.read(path, frame="colour")


def test_robot_head_is_read_in_the_files_frame():
    session = synthetic(50)
    robot_world = np.array([0.0, 0.14, 0.13])   # ObjectFile.xml's (0, -140, 130) mm in DREAM's frame
    towards = robot_world - session.skeleton["head"]
    session.head_gaze[:] = towards / np.linalg.norm(towards, axis=1, keepdims=True)
    assert dream.analyse(session)["gaze"]["at_robot_fraction_of_known"] == 1.0
    session.frame = "world"                      # the same numbers in rigsense's axes: 14 cm below
    assert dream.analyse(session)["gaze"]["at_robot_fraction_of_known"] == 0.0


def test_joint_names_both_spellings():
    session = synthetic()
    for alias in ("shoulder_center", "shoulder_centre", "sholder_center", "ShoulderCenter"):
        np.testing.assert_array_equal(session.skeleton[alias], session.joints()[:, 0])
    assert "left_shoulder" in session.skeleton and "shoulder_left" in session.skeleton
    np.testing.assert_array_equal(session.skeleton["left_hand"], session.skeleton["hand_left"])
    assert set(session.skeleton) == set(dream.JOINTS)
    assert session.confidence["shoulder_right"].shape == (50,)


def test_nulls_become_nan_and_are_written_back_as_null(tmp_path):
    doc = document(4)
    doc["skeleton"]["head"]["x"][1] = None        # a partial position: the whole sample goes
    doc["skeleton"]["hand_left"]["x"][2] = None
    doc["skeleton"]["hand_left"]["y"][2] = None
    doc["skeleton"]["hand_left"]["z"][2] = None
    doc["skeleton"]["hand_left"]["confidence"][2] = None
    doc["head_gaze"]["ry"][3] = None
    session = dream.read(write_doc(tmp_path, doc))
    assert np.isnan(session.skeleton["head"][1]).all() and np.isfinite(session.skeleton["head"][0]).all()
    assert np.isnan(session.skeleton["hand_left"][2]).all() and np.isnan(session.confidence["hand_left"][2])
    assert np.isnan(session.head_gaze[3]).all() and np.isfinite(session.head_gaze[:3]).all()
    assert any("some of x, y, z null" in issue for issue in session.issues)
    out = dream.write(session, tmp_path / "back.json")
    validate(out)
    again = json.loads(out.read_text())
    assert again["skeleton"]["head"]["x"][1] is None and again["skeleton"]["head"]["y"][1] is None
    assert again["head_gaze"]["rx"][3] is None


def test_reads_the_1_0_layout_and_a_1_2_task_object(tmp_path):
    doc = document()
    doc.update(ados={"initial": 12}, participant={"id": 3, "gender": "female", "age": 60})
    session = dream.read(write_doc(tmp_path, doc))
    assert session.ados == {"initial": 12} and session.participant["age"] == 60
    doc = document()
    doc["task"] = {"ability": "JA", "difficultyLevel": 2, "start": 0, "end": 10, "index": 1}
    session = dream.read(write_doc(tmp_path, doc, "v12.json"))
    assert session.task["ability"] == "JA"
    out = dream.write(tmp_path / "v12.json", tmp_path / "as11.json")   # a file rewritten as 1.1
    validate(out)
    written = json.loads(out.read_text())
    assert written["task"] == "JA" and written["task_object"]["difficultyLevel"] == 2


def test_a_correctly_spelt_joint_is_read_too(tmp_path):
    doc = document()
    doc["skeleton"]["shoulder_center"] = doc["skeleton"].pop("sholder_center")
    assert dream.read(write_doc(tmp_path, doc)).skeleton["sholder_center"].shape == (3, 3)


# --- bad input: the file and the field named, never a crash, never a silent wrong number -------

def bad(tmp_path, doc, *fragments, **kwargs):
    path = write_doc(tmp_path, doc)
    with pytest.raises(dream.DreamFormatError) as caught:
        dream.read(path, **kwargs)
    message = str(caught.value)
    assert str(path) in message, message
    for fragment in fragments:
        assert fragment in message, message
    assert isinstance(caught.value, ValueError)
    return caught.value


def test_not_json_not_utf8_not_an_object(tmp_path):
    bad(tmp_path, "{\"frame_rate\": 25,", "not JSON")
    (tmp_path / "s.json").write_bytes(b"\xff\xfe{}")
    with pytest.raises(dream.DreamFormatError, match="not UTF-8"):
        dream.read(tmp_path / "s.json")
    bad(tmp_path, "[1, 2]", "must be an object")
    bad(tmp_path, "[" * 100000 + "]" * 100000, "s.json")
    bad(tmp_path, "", "not JSON")


def test_missing_fields(tmp_path):
    for remove, field in ((("frame_rate",), "frame_rate"), (("skeleton",), "skeleton"),
                          (("skeleton", "elbow_left"), "skeleton.elbow_left"),
                          (("skeleton", "head", "y"), "skeleton.head.y"),
                          (("skeleton", "head", "confidence"), "skeleton.head.confidence"),
                          (("head_gaze",), "head_gaze"), (("eye_gaze", "rz"), "eye_gaze.rz")):
        doc = document()
        node = doc
        for key in remove[:-1]:
            node = node[key]
        del node[remove[-1]]
        error = bad(tmp_path, doc, field, "missing")
        assert error.field == field


def test_missing_gaze_is_nan_when_not_strict(tmp_path):
    doc = document()
    del doc["eye_gaze"]
    session = dream.read(write_doc(tmp_path, doc), strict=False)
    assert np.isnan(session.eye_gaze).all() and any("eye_gaze" in i for i in session.issues)


def test_unequal_lengths(tmp_path):
    doc = document(5)
    doc["skeleton"]["wrist_right"]["z"] = [1.0] * 4
    bad(tmp_path, doc, "skeleton.wrist_right.z", "4 samples", "5")
    session = dream.read(write_doc(tmp_path, doc), strict=False)
    assert len(session) == 4 and session.head_gaze.shape == (4, 3)
    assert any("unequal length" in i for i in session.issues)


@pytest.mark.parametrize("value,what", [("12.5", "string"), (True, "boolean"), ([1], "array"), ({"v": 1}, "object")])
def test_strings_and_other_types_where_numbers_belong(tmp_path, value, what):
    doc = document()
    doc["skeleton"]["elbow_right"]["y"][2] = value
    bad(tmp_path, doc, "skeleton.elbow_right.y[2]", what)


def test_non_finite_and_out_of_range(tmp_path):
    bad(tmp_path, json.dumps(document()).replace('"frame_rate": 25.0', '"frame_rate": NaN'), "NaN")
    text = json.dumps(document()).replace('"x": [1.0, 1.0, 1.0]', '"x": [1.0, 1e400, 1.0]', 1)
    bad(tmp_path, text, "skeleton.head.x[1]", "finite")
    doc = document()
    doc["head_gaze"]["rx"][0] = 1.5
    bad(tmp_path, doc, "head_gaze.rx[0]", "[-1, 1]")
    doc = document()
    doc["skeleton"]["head"]["x"] = "1,2,3"
    bad(tmp_path, doc, "skeleton.head.x", "array")
    for rate in ("25", 0, -25, True, None):
        doc = document()
        doc["frame_rate"] = rate
        bad(tmp_path, doc, "frame_rate", "> 0")


def test_huge_file_is_refused_before_reading(tmp_path):
    path = write_doc(tmp_path, document(1000))
    with pytest.raises(dream.DreamFormatError, match="max_bytes=1000"):
        dream.read(path, max_bytes=1000)
    assert len(dream.read(path)) == 1000
    assert dream.DEFAULT_MAX_BYTES >= 256 * 1024 * 1024


def test_missing_file_is_an_oserror_naming_it(tmp_path):
    with pytest.raises(OSError, match="nothere.json"):
        dream.read(tmp_path / "nothere.json")


def test_writer_refuses_metadata_the_schema_refuses(tmp_path):
    session = synthetic()
    for metadata, field in (({"participant": {"id": "7"}}, "participant.id"), ({"participant": {"id": 1, "gender": "m"}}, "gender"),
                            ({"task": 3}, "task"), ({"condition": 1}, "condition"),
                            ({"ados": {"preTest": {"protocol": "x", "total": 3}}}, "ados.preTest.module"),
                            ({"ados": {"preTest": {"protocol": "x", "total": "3", "module": 1}}}, "ados.preTest.total")):
        with pytest.raises(ValueError, match=field):
            dream.write(session, tmp_path / "m.json", metadata)
    assert not (tmp_path / "m.json").exists()


def test_writer_defaults_validate_and_headings_stay_in_range(tmp_path):
    session = synthetic(metadata={})
    session.head_gaze[0] = [2.0, 0.0, 0.0]      # not a unit vector: scaled to one
    path = dream.write(session, tmp_path / "d.json")
    validate(path)
    doc = json.loads(path.read_text())
    assert doc["participant"] == {"id": 0} and doc["condition"] is None and doc["task"] == ""
    assert doc["head_gaze"]["rx"][0] == -1.0    # unit length, in DREAM's axes (x negated)


# --- rigsense sessions <-> DREAM ----------------------------------------------------------------

@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    from rigsense.sim import simulate

    out = tmp_path_factory.mktemp("dream_sim") / "session"
    simulate(out, seconds=1, seed=1, fps=25)  # DREAM's 25 Hz; the round trip needs no more than a second
    return out


def world_skeleton(directory):
    session = world.open_session(str(directory))
    stream = session.find("kinect0", "skeleton")
    pose = session.rig.sensor("kinect0").world_from_sensor
    return np.asarray(stream.timestamps_s), np.asarray(stream.joints) @ np.asarray(pose.R).T + np.asarray(pose.t).reshape(3)


def angle_deg(a, b):
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    b = b / np.linalg.norm(b, axis=1, keepdims=True)
    return np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", a, b), -1, 1)))


@pytest.mark.parametrize("which", ["simulated", "example"])
def test_round_trip_skeleton_1mm_gaze_0_1deg(tmp_path, request, which):
    source = request.getfixturevalue("simulated") if which == "simulated" else EXAMPLE
    if not (source / "session.json").exists():
        pytest.skip(f"{source} absent")
    exported = dream.write(source, tmp_path / "s.json", {"participant": {"id": 4}, "condition": "SHT", "task": "JA"})
    validate(exported)
    imported = dream.to_rigsense_session(dream.read(exported), tmp_path / "imported")
    times_a, joints_a = world_skeleton(source)
    times_b, joints_b = world_skeleton(imported)
    assert joints_a.shape == joints_b.shape and joints_a.shape[0] == (25 if which == "simulated" else 10)
    np.testing.assert_allclose(times_b, times_a, atol=1e-6)
    assert np.nanmax(np.linalg.norm(joints_a - joints_b, axis=2)) < 1e-3
    for truth, log in (("ground_truth/getHeadGaze", "results/getHeadGaze"), ("ground_truth/getEyeGaze", "results/getEyeGaze")):
        a = world.open_session(str(source)).find_log(truth)
        b = world.open_session(str(imported)).find_log(log)
        assert len(a) == len(b)
        assert angle_deg(a.values[:, :3], b.values[:, :3]).max() < 0.1
    # Back again: the same file, metadata included.
    again = dream.read(dream.write(imported, tmp_path / "again.json"))
    first = dream.read(exported)
    np.testing.assert_allclose(again.joints(), first.joints(), atol=1e-5)
    np.testing.assert_allclose(again.eye_gaze, first.eye_gaze, atol=1e-6)
    assert again.participant == {"id": 4} and again.condition == "SHT" and again.task == "JA"
    assert world.open_session(str(imported)).issues == []


def test_untracked_samples_are_null(tmp_path):
    session = synthetic(10)
    for joint in dream.JOINTS:
        session.skeleton[joint][3] = np.nan
        session.confidence[joint][3] = 0.25
    folder = dream.to_rigsense_session(session, tmp_path / "imp")
    stream = world.open_session(str(folder)).find("kinect0", "skeleton")
    assert stream.tracked[3] is False and stream.tracked[2] is True
    back = dream.from_rigsense(folder)
    # The file's confidence travels in results/dream_confidence, as given.
    assert np.isnan(back.skeleton["head"][3]).all() and back.confidence["head"][3] == 0.25


def test_runner_output_folder(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    joints = np.arange(30, dtype=float).reshape(10, 3) / 100.0
    lines = []
    for k in range(5):
        t = 0.2 * k
        topic = "/sensoryInterpretation/{}:o".format
        lines.append({"function": "getBodyPose", "state": 1, "timestamp_s": t, "topic": topic("getBodyPose"),
                      "vector": (joints + k / 1000).ravel().tolist()})
        lines.append({"function": "getHeadGaze2", "state": 1, "timestamp_s": t, "topic": topic("getHeadGaze2"),
                      "vector": [0.0, 0.0, -1.0]})
        lines.append({"function": "getEyeGaze", "state": int(k != 2), "timestamp_s": t, "topic": topic("getEyeGaze"),
                      "vector": [0.0, 0.6, -0.8] if k != 2 else []})
    (run / "primitives.jsonl").write_text("\n".join(json.dumps(m) for m in lines) + "\n")
    session = dream.from_rigsense(run)
    assert session.frame_rate == 5.0 and len(session) == 5
    np.testing.assert_allclose(session.skeleton["shoulder_centre"][1], joints[0] + 0.001)
    np.testing.assert_allclose(session.skeleton["hand_right"][4], joints[9] + 0.004)
    assert np.isnan(session.eye_gaze[2]).all() and np.allclose(session.eye_gaze[3], [0, 0.6, -0.8])
    validate(dream.write(run, tmp_path / "run.json"))
    # A run in DREAM's layout (millimetres, axes not in the log) is refused, not misread as metres.
    (run / "primitives.jsonl").write_text(json.dumps({"function": "getBodyPose", "state": 1, "timestamp_s": 0.0,
                                                      "topic": "/sensoryAnalysis/getBodyPose:o",
                                                      "vector": [100.0] * 30}) + "\n")
    with pytest.raises(ValueError, match="DREAM's layout"):
        dream.from_rigsense(run)


def test_not_a_session_folder(tmp_path):
    with pytest.raises(ValueError, match="neither a rigsense session"):
        dream.from_rigsense(tmp_path)


# --- analytics and the report ---------------------------------------------------------------------

def test_object_file_and_gaze_at_robot():
    settings = dream.read_object_file(data_path("dream/calibration/ObjectFile.xml"))
    assert settings["robot_head_mm"] == (0.0, -140.0, 130.0) and settings["gaze_radius_mm"] == 200.0
    assert settings["mutual_gaze_bounds_mm"] == (-180.0, 70.0, -50.0, 450.0)
    head = np.array([[0.0, 0.2, 1.0]] * 4)
    robot = np.array([0.0, -0.14, 0.13])
    towards = robot - head[0]
    side = np.cross(towards, [1.0, 0, 0])
    side /= np.linalg.norm(side)
    headings = np.array([towards, towards + side * 0.15 * np.linalg.norm(towards) / 0.9, -towards, [np.nan] * 3])
    # 0.15 / 0.9 of the distance sideways: the ray passes about 150 mm from the head: still at it.
    result = dream.gaze_at_robot(head, headings, robot * 1000, 200.0)
    assert result.tolist() == [1, 1, 0, -1]
    assert dream.gaze_at_robot(head[:2], headings[1:2].repeat(2, 0), robot * 1000, 100.0).tolist() == [0, 0]


def test_bad_object_file(tmp_path):
    (tmp_path / "o.xml").write_text("<opencv_storage><RobotHead>0 x 1</RobotHead></opencv_storage>")
    with pytest.raises(dream.DreamFormatError, match="RobotHead"):
        dream.read_object_file(tmp_path / "o.xml")
    (tmp_path / "o.xml").write_text("<opencv_storage")
    with pytest.raises(dream.DreamFormatError, match="not XML"):
        dream.read_object_file(tmp_path / "o.xml")


def test_arms_extended_closed_form():
    straight = np.zeros((1, 10, 3))
    straight[0, 2], straight[0, 3], straight[0, 4], straight[0, 5] = [-.15, 0, 0], [-.15, 0, .2], [-.15, 0, .4], [-.15, 0, .45]
    straight[0, 6:] = straight[0, 2:6] * [-1, 1, 1]
    bent = straight.copy()
    bent[0, 4], bent[0, 5] = [-.15, -0.2, 0.2], [-.15, -0.25, 0.2]
    bent[0, 8], bent[0, 9] = [.15, -0.2, 0.2], [.15, -0.25, 0.2]
    hanging = straight.copy()          # straight but hanging down: not extended
    for arm in (slice(2, 6), slice(6, 10)):
        hanging[0, arm] = hanging[0, arm.start] + np.array([[0, 0, 0], [0, -.2, 0], [0, -.4, 0], [0, -.45, 0]])
    assert dream.arms_extended(np.concatenate([straight, bent, hanging])).tolist() == [True, False, False]


def test_analyse_uses_the_body_kernels():
    from rigsense import body

    session = synthetic(500)
    result = dream.analyse(session, robot_head_mm=(0, -300, 0))
    joints = session.joints()
    angles = body.arm_angles(joints, "upper_body")
    assert result["arm_angles_deg"]["left_elevation"]["median"] == round(float(np.median(angles[:, 0])), 2)
    assert result["waving"]["seconds"] == round(body.is_waving(joints, "upper_body", 25.0).sum() / 25.0, 3)
    for name, seconds in result["seconds"].items():
        assert abs(sum(seconds.values()) - 499 / 25.0) < 1e-6, name
    assert set(result["seconds"]["zones"]) <= {"left (x < 0)", "right (x >= 0)", "not tracked"}
    assert result["posture"] is None
    assert dream.analyse(session, floor_y=-1.0)["posture"] is not None
    json.dumps(result)


def test_report_writes_markdown_and_figures(tmp_path):
    result = dream.report(synthetic(200), tmp_path / "r")
    text = (tmp_path / "r" / "report.md").read_text()
    for figure in ("pie_zones.png", "pie_gaze.png", "pie_activity.png", "trajectory.png", "hand_right_y.png"):
        assert (tmp_path / "r" / figure).stat().st_size > 1000 and f"({figure})" in text
    assert json.loads((tmp_path / "r" / "analytics.json").read_text())["samples"] == result["samples"] == 200


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "rigsense.dream", *map(str, args)], capture_output=True, text=True,
                          timeout=120)


def test_commands(tmp_path):
    for command in ("export", "import", "report"):
        done = run_cli(command, "--help")
        assert done.returncode == 0 and done.stdout.startswith(f"usage: python -m rigsense.dream {command}")
    meta = tmp_path / "meta.json"
    meta.write_text(json.dumps({"participant": {"id": 9}, "condition": "RET", "task": "IM"}))
    done = run_cli("export", EXAMPLE, tmp_path / "e.json", "--metadata", meta)
    assert done.returncode == 0, done.stderr
    validate(tmp_path / "e.json")
    assert dream.read(tmp_path / "e.json").participant == {"id": 9}
    done = run_cli("import", tmp_path / "e.json", tmp_path / "imported")
    assert done.returncode == 0, done.stderr
    assert len(world.open_session(str(tmp_path / "imported")).find("kinect0", "skeleton")) == 10
    (tmp_path / "broken.json").write_text("{")
    done = run_cli("report", tmp_path / "e.json", tmp_path / "broken.json", "--out", tmp_path / "rep", "--no-plots")
    assert done.returncode == 1 and "broken.json: not JSON" in done.stderr
    assert (tmp_path / "rep" / "e" / "report.md").exists()
    assert len((tmp_path / "rep" / "summary.csv").read_text().splitlines()) == 2
    done = run_cli("import", tmp_path / "broken.json", tmp_path / "x")
    assert done.returncode == 2 and "broken.json" in done.stderr and "Traceback" not in done.stderr
    (tmp_path / "bad_meta.json").write_text("{participant")
    done = run_cli("export", EXAMPLE, tmp_path / "z.json", "--metadata", tmp_path / "bad_meta.json")
    assert done.returncode == 2 and "bad_meta.json: not JSON" in done.stderr
    done = run_cli("export", tmp_path, tmp_path / "y.json")
    assert done.returncode == 2 and "neither a rigsense session" in done.stderr


def test_an_empty_session_reads_reports_and_writes(tmp_path):
    session = dream.read(write_doc(tmp_path, document(0)))
    assert len(session) == 0 and session.head_gaze.shape == (0, 3)
    result = dream.report(session, tmp_path / "r")
    assert result["samples"] == 0 and result["seconds"]["gaze"] == {}
    validate(dream.write(session, tmp_path / "empty.json"))


def test_report_in_two_processes(tmp_path):
    files = [dream.write(synthetic(100, seed=k), tmp_path / f"s{k}.json") for k in range(3)]
    done = run_cli("report", *files, "--out", tmp_path / "rep", "--no-plots", "--jobs", "2", "--quiet")
    assert done.returncode == 0, done.stderr
    rows = (tmp_path / "rep" / "summary.csv").read_text().splitlines()
    assert len(rows) == 4 and [json.loads(r.split(",")[0]) for r in rows[1:]] == [str(f) for f in files]
