"""The runner's face_recognition module end to end: LBP + SVM models trained with
rigsense.face.FaceRecognizer and saved, loaded by the runner, applied to the selected camera's face
of a replayed simulated session, published as F17 identifyFace and F18 identifyFaceExpression.

Identity: the model knows the 15 people of Yale A and the simulated child (label 100), learnt from
a session of another seed; the child must be recognised. The same model without the child, with
face_id_min_probability set, must call the face unknown instead of naming one of the 15.

Expression: Yale's neutral/happy/sad photographs alone do not transfer to the simulated face (its
answers there are near chance, docs/runner.md), so the expression model also learns the child's
frames of the training session as happy (the face is smiling); F18 must then say happy, which also
shows that F18 comes from the expression model and F17 from the identity one."""
from collections import Counter

import numpy as np
import pytest

from conftest import data_path, run_runner
from rigsense import face, world
from rigsense.eval_faces import load_yale, read_grey
from rigsense.sim import simulate

CHILD = 100
HAPPY = 1
MIN_PROBABILITY = 0.4


def _face_regions(session_dir):
    """Every camera frame's face as the module cuts it: a square twice the face's size around it."""
    options = face.FaceDetectorOptions()
    options.equalize_histogram = False  # as the scorer: the simulator's bright background
    options.scale_factor = 1.05
    detector = face.FaceDetector(options)
    session = world.open_session(str(session_dir))
    regions = []
    for sensor in session.rig.sensors:
        if sensor.kind != "camera":
            continue
        for path in session.find(sensor.id, "colour").files:
            image = world.read_colour(path)
            grey = image if image.ndim == 2 else image.mean(axis=2).astype(np.uint8)
            found = detector.detect(grey)
            if not found:
                continue
            x, y, w, h, _ = max(found, key=lambda f: f[2] * f[3])
            cx, cy, side = x + w / 2, y + h / 2, 2 * max(w, h)
            x0, y0 = int(max(0, cx - side / 2)), int(max(0, cy - side / 2))
            regions.append(np.ascontiguousarray(grey[y0:int(cy + side / 2), x0:int(cx + side / 2)]))
    return regions


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    yale = data_path("expressions/yalefaces")
    folder = tmp_path_factory.mktemp("models")
    people, subjects = [], []
    for path in sorted(yale.iterdir()):
        if path.name.startswith("subject"):
            people.append(read_grey(path))
            subjects.append(int(path.name[len("subject"):len("subject") + 2]))
    training_session = folder / "training_session"
    simulate(training_session, seconds=4.0, seed=5, fps=5.0)
    child = _face_regions(training_session)
    assert len(child) >= 20, f"the detector found the child in only {len(child)} training frames"
    with_child = face.FaceRecognizer(task="identity")
    with_child.fit(people + child, np.array(subjects + [CHILD] * len(child)))
    with_child.save(str(folder / "identity.yml"))
    strangers = face.FaceRecognizer(task="identity")
    strangers.fit(people, np.array(subjects))
    strangers.save(str(folder / "strangers.yml"))
    images, labels, _, _ = load_yale(yale)  # 0 normal (neutral), 1 happy, 2 sad: the seed's codes
    expressions = face.FaceRecognizer(task="expression")
    expressions.fit(images + child, np.concatenate([labels, np.full(len(child), HAPPY)]))
    expressions.save(str(folder / "expression.yml"))
    session = folder / "session"
    simulate(session, seconds=6.0, seed=6, fps=5.0)
    return folder, session


def _replay(folder, session, identity_model, out):
    return run_runner({"modules": ["camera_selection", "face_recognition"],
                       "identity_model": identity_model, "expression_model": "expression.yml",
                       "thresholds": {"face_id_min_probability": MIN_PROBABILITY},
                       "sources": [{"kind": "replay", "id": "*", "uri": str(session), "realtime": True}]},
                      folder, out)


def test_the_child_is_identified_and_an_expression_published(models):
    folder, session = models
    messages = _replay(folder, session, "identity.yml", "known")
    faces = [m for m in messages if m["function"] == "identifyFace"]
    valid = [m for m in faces if m["state"] == 1]
    # 6 s at 5 fps: 30 sets; a face on the selected camera in most, one recognition at most per 0.2 s.
    assert len(valid) >= 15, Counter(m.get("note", "") for m in faces)
    assert all(m["vector"] == [CHILD] for m in valid), Counter(m["vector"][0] for m in valid)
    assert all(m["note"].startswith("probability ") and float(m["note"].split()[1]) >= MIN_PROBABILITY
               for m in valid)
    expressions = [m for m in messages if m["function"] == "identifyFaceExpression" and m["state"] == 1]
    assert len(expressions) >= 15
    happy = [m for m in expressions if m["vector"] == [HAPPY]]
    assert len(happy) >= 0.9 * len(expressions), Counter(m["vector"][0] for m in expressions)


def test_a_face_the_model_does_not_know_is_published_as_unknown(models):
    folder, session = models
    faces = [m for m in _replay(folder, session, "strangers.yml", "strangers") if m["function"] == "identifyFace"]
    assert faces and not [m for m in faces if m["state"] == 1], Counter(m["vector"][0] for m in faces if m["state"])
    assert sum("unknown face" in m.get("note", "") for m in faces) >= 15, Counter(m.get("note") for m in faces)
