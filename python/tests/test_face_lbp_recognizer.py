"""FaceRecognizer over the bindings on a real-data subset (AT&T identity, Yale detection), with
OpenCV's LBPH recogniser as the peer; the full numbers come from scripts/eval-recognition."""
import cv2
import numpy as np
import pytest
from conftest import data_path

from rigsense import _face_lbp as lbp_module

try:
    import rigsense.face as face
except ImportError:
    face = lbp_module


def att_split(root, subjects=15):
    train, test = ([], []), ([], [])
    for s in range(1, subjects + 1):
        for k in range(1, 11):
            image = cv2.imread(str(root / f"s{s}" / f"{k}.pgm"), cv2.IMREAD_GRAYSCALE)
            target = train if k <= 8 else test
            target[0].append(image)
            target[1].append(s)
    return (train[0], np.array(train[1])), (test[0], np.array(test[1]))


def test_identity_subset_matches_or_beats_lbph(tmp_path):
    (train_images, train_labels), (test_images, test_labels) = att_split(data_path("faces/att_faces"))
    recognizer = face.FaceRecognizer(task="identity", input="cropped", keep_size=True)
    report = recognizer.fit(train_images, train_labels)
    assert report["used"] == len(train_images) and report["skipped"] == []
    results = [recognizer.predict(image) for image in test_images]
    ours = np.mean([label == truth for (label, _), truth in zip(results, test_labels)])
    assert all(0.0 < p <= 1.0 for _, p in results)
    lbph = cv2.face.LBPHFaceRecognizer_create(1, 8, 8, 8)
    lbph.train(train_images, train_labels.astype(np.int32))
    peer = np.mean([lbph.predict(image)[0] == truth for image, truth in zip(test_images, test_labels)])
    assert ours >= 0.95 and ours >= peer - 1 / len(test_labels), (ours, peer)

    path = tmp_path / "identity.model"
    recognizer.save(str(path))
    loaded = face.FaceRecognizer.load(str(path))
    assert [loaded.predict(i) for i in test_images] == results
    path.write_bytes(path.read_bytes()[:-50])
    with pytest.raises(OSError):
        face.FaceRecognizer.load(str(path))


def test_yale_detection_and_expected_misses():
    root = data_path("expressions/yalefaces")
    from rigsense.eval_faces import read_grey  # GIF through PIL (cv2.imread does not read GIF)

    images = [read_grey(root / f"subject{s:02d}.{label}") for s in (1, 2, 3) for label in ("normal", "happy")]
    labels = np.array([0, 1] * 3)
    recognizer = face.FaceRecognizer(task="expression")
    assert recognizer.fit(images, labels)["used"] == 6
    assert recognizer.crop(images[0]).shape == (128, 128)
    assert recognizer.predict(np.full((243, 320), 200, np.uint8)) is None  # no face: None, not an error
    with pytest.raises(ValueError, match="two classes"):
        face.FaceRecognizer(task="expression").fit(images, np.zeros(6, int))
    aligner = face.FaceAligner()
    found = aligner.align(images[0])
    assert found is not None and found["crop"].shape == (128, 128) and found["box"][2] > 80


def test_bad_arguments():
    with pytest.raises(ValueError, match="task"):
        face.FaceRecognizer(task="age")
    with pytest.raises(ValueError, match="classifier"):
        face.FaceRecognizer(classifier="tree")
    with pytest.raises(ValueError, match="not trained"):
        face.FaceRecognizer(input="cropped").predict(np.zeros((64, 64), np.uint8))


def test_nested_loso_is_plain_loso_without_a_choice_and_never_sees_the_held_out_labels():
    """rigsense.eval_faces.nested_loso (docs/face-lbp.md, the nested figure) on Yale
    subjects 01-06: with one candidate there is nothing to choose, so it predicts exactly what plain
    leave-one-subject-out of that setting predicts; with two, each fold's choice is one of them and
    does not change when the held-out subject's own labels are changed (the choice is made on the
    other subjects alone)."""
    from rigsense.eval_faces import evaluate, folds_for, load_yale, nested_loso

    images, labels, subjects, _ = load_yale(data_path("expressions/yalefaces"))
    keep = np.flatnonzero(subjects <= 6)
    images, labels, subjects = [images[i] for i in keep], labels[keep], subjects[keep]
    options = dict(task="expression", input="detect", classifier="svm")
    plain = evaluate(images, labels, folds_for("loso", labels, subjects, 0, 0), radius=1.0, **options)
    one = nested_loso(images, labels, subjects, search={"radius": (1.0,)}, **options)
    assert one["predicted"].tolist() == plain["predicted"].tolist()
    assert one["accuracy"] == plain["accuracy"] and one["chosen"] == [{"radius": 1.0}] * 6

    search = {"radius": (1.0, 2.0)}
    two = nested_loso(images, labels, subjects, search=search, **options)
    assert len(two["chosen"]) == 6 and all(c in ({"radius": 1.0}, {"radius": 2.0}) for c in two["chosen"])
    relabelled = labels.copy()
    first = subjects == subjects[0]
    relabelled[first] = (labels[first] + 1) % 3  # the held-out subject of fold 0, every label wrong
    changed = nested_loso(images, relabelled, subjects, search=search, **options)
    assert changed["chosen"][0] == two["chosen"][0]
