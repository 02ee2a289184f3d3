"""rigsense-extract --identity-model / --expression-model: LBP + SVM models trained here on Yale A
photographs (rigsense.face.FaceRecognizer), the command run on held-out photographs of the same
people. The oracle: FaceRecognizer's own prediction on the same face, the square of twice the
extent of the row's 68 landmarks (face::recognition_region, as the runner's face_recognition module
gives a face to the recognisers). Without a model the columns are there and nan; a model that cannot
be read exits 2 naming the file."""
import csv
import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import app_path, data_path

from rigsense import face
from rigsense.eval_faces import load_yale, read_grey

SUBJECTS = range(1, 9)
TRAIN = ("normal", "happy", "sad", "sleepy", "surprised", "glasses")
HELD_OUT = ("noglasses", "wink")


@pytest.fixture(autouse=True)
def built_command():
    """Skips (naming it) when rigsense-extract is not built; python -m rigsense.extract runs it."""
    return app_path("rigsense-extract")


def extract(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "rigsense.extract", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    yale = data_path("expressions/yalefaces")
    folder = tmp_path_factory.mktemp("models")
    images = [read_grey(yale / f"subject{s:02d}.{kind}") for s in SUBJECTS for kind in TRAIN]
    identity = face.FaceRecognizer(task="identity")
    identity.fit(images, np.array([s for s in SUBJECTS for _ in TRAIN]))
    identity.save(str(folder / "identity.model"))
    images, labels, _, _ = load_yale(yale)  # 0 normal, 1 happy, 2 sad: the seed's codes
    expression = face.FaceRecognizer(task="expression")
    expression.fit(images, labels)
    expression.save(str(folder / "expression.model"))
    photos = folder / "held_out"
    photos.mkdir()
    import cv2

    truth = {}
    for s in SUBJECTS:
        for kind in HELD_OUT:
            name = f"subject{s:02d}_{kind}.png"
            assert cv2.imwrite(str(photos / name), read_grey(yale / f"subject{s:02d}.{kind}"))
            truth[name] = s
    return folder, identity, expression, photos, truth


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def recognition_region(grey, row):
    """face::recognition_region of the row's landmarks: the square of twice their larger extent."""
    x = np.array([float(row[f"x_{i}"]) for i in range(68)])
    y = np.array([float(row[f"y_{i}"]) for i in range(68)])
    cx, cy = (x.min() + x.max()) / 2, (y.min() + y.max()) / 2
    side = 2.0 * max(x.max() - x.min(), y.max() - y.min())
    x0, y0, n = math.floor(cx - side / 2), math.floor(cy - side / 2), math.ceil(side)
    x1, y1 = min(x0 + n, grey.shape[1]), min(y0 + n, grey.shape[0])
    return np.ascontiguousarray(grey[max(y0, 0):y1, max(x0, 0):x1])


def test_labels_are_the_recognisers_own_predictions_on_the_face(models, tmp_path):
    folder, identity, expression, photos, truth = models
    done = extract(photos, "--out", tmp_path, "--quiet", "--identity-model", folder / "identity.model",
                   "--expression-model", folder / "expression.model")
    assert done.returncode == 0, done.stderr
    rows = read_rows(tmp_path / "held_out.csv")
    assert sorted(r["source"] for r in rows) == sorted(truth)
    import cv2

    found = right = 0
    for r in rows:
        if r["success"] != "1":
            assert r["identity_label"] == "nan" and r["expression_label"] == "nan"
            continue
        found += 1
        region = recognition_region(cv2.imread(str(photos / r["source"]), cv2.IMREAD_GRAYSCALE), r)
        for task, model in (("identity", identity), ("expression", expression)):
            want = model.predict(region)
            if want is None:
                assert r[f"{task}_label"] == "nan", r["source"]
                continue
            assert int(r[f"{task}_label"]) == want[0], (r["source"], task)
            assert float(r[f"{task}_probability"]) == pytest.approx(want[1], abs=1e-9), (r["source"], task)
        right += r["identity_label"] != "nan" and int(r["identity_label"]) == truth[r["source"]]
    assert found >= 14, f"faces in {found} of {len(rows)} held-out photographs"
    assert right >= 14, f"{right} of {len(rows)} identities right"  # 16 on 2026-12-24


def test_without_models_the_columns_are_nan_and_columns_selects_them(models, tmp_path):
    folder, _, _, photos, _ = models
    done = extract(photos, "--out", tmp_path, "--quiet", "--max-frames", 2, "--columns", "source,success,identity_*")
    assert done.returncode == 0, done.stderr
    rows = read_rows(tmp_path / "held_out.csv")
    assert list(rows[0]) == ["source", "success", "identity_label", "identity_probability"]
    assert all(r["identity_label"] == "nan" and r["identity_probability"] == "nan" for r in rows)
    done = extract(photos, "--out", tmp_path, "--quiet", "--max-frames", 2, "--format", "jsonl",
                   "--columns", "frame,expression_*", "--expression-model", folder / "expression.model")
    assert done.returncode == 0, done.stderr
    import json

    lines = [json.loads(line) for line in (tmp_path / "held_out.jsonl").read_text().splitlines()]
    assert [list(x) for x in lines] == [["frame", "expression_label", "expression_probability"]] * 2
    assert all(x["expression_label"] in (0, 1, 2) and 0 < x["expression_probability"] <= 1 for x in lines)


def test_a_model_that_cannot_be_read_exits_2_naming_the_file(models, tmp_path):
    _, _, _, photos, _ = models
    garbage = tmp_path / "garbage.model"
    garbage.write_text("not a model\n")
    for flag, path in (("--identity-model", garbage), ("--expression-model", tmp_path / "missing.model")):
        done = extract(photos, "--out", tmp_path / "out", flag, path)
        assert done.returncode == 2, done.stderr
        assert f"{flag}: {path}" in done.stderr, done.stderr
        assert not (tmp_path / "out" / "held_out.csv").exists()
