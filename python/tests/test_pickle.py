"""Results and models pickle (issue 29): every options class of every module comes back with every
field equal, a changed one included; the trained models (SVM, kNN, the face recogniser, the
speaker recogniser, the pupil refiner) come back predicting what they predicted; copy.deepcopy and
a process pool's pickling work the same way (rigsense/_pickling.py)."""
import copy
import importlib
import pickle

import numpy as np
import pytest

from rigsense import audio, face
from rigsense._pickling import option_fields

MODULES = ["geometry", "face", "body", "audio", "tracking", "world"]


def same(x, y):
    if type(x) is not type(y):
        return False
    if type(x).__name__.endswith(("Options", "Geometry")):
        fx, fy = option_fields(x), option_fields(y)
        return fx.keys() == fy.keys() and all(same(fx[k], fy[k]) for k in fx)
    if isinstance(x, np.ndarray):
        return np.array_equal(x, y, equal_nan=True)
    return x == y or (x != x and y != y)


def options_classes():
    for name in MODULES:
        module = importlib.import_module("rigsense." + name)
        for attr in sorted(dir(module)):
            cls = getattr(module, attr)
            if attr.endswith("Options") and isinstance(cls, type) and cls.__module__.startswith("rigsense._"):
                yield pytest.param(cls, id=f"{name}.{attr}")


@pytest.mark.parametrize("cls", options_classes())
def test_an_options_object_pickles_with_every_field(cls):
    options = cls()
    changed = None
    for name, value in option_fields(options).items():
        if isinstance(value, float) and np.isfinite(value):
            try:
                setattr(options, name, value + 0.25 if value < 1 else value * 0.75)
            except (TypeError, ValueError, AttributeError):
                continue
            changed = name
            break
    back = pickle.loads(pickle.dumps(options))
    assert same(options, back), cls.__name__
    assert same(options, copy.deepcopy(options))
    if changed:
        assert getattr(back, changed) == getattr(options, changed) != getattr(cls(), changed)


def test_trained_classifiers_pickle_and_predict_the_same():
    rng = np.random.default_rng(0)
    X = np.abs(rng.standard_normal((40, 16)))  # histogram-like: chi2 wants non-negative features
    y = (X[:, 0] > 0.7).astype(int)
    for model in (face.SvmClassifier(), face.KnnClassifier(k=3)):
        model.fit(X, y)
        back = pickle.loads(pickle.dumps(model))
        assert np.array_equal(back.predict(X), model.predict(X)), type(model).__name__
    recogniser = face.FaceRecognizer(input="cropped")
    faces = [rng.integers(0, 255, (64, 64), dtype=np.uint8) for _ in range(6)]
    recogniser.fit(faces, np.array([0, 1, 0, 1, 0, 1]))
    back = copy.deepcopy(recogniser)
    for image in faces:
        a, b = recogniser.predict(image), back.predict(image)
        assert a == b  # (label, score)


def test_the_pupil_refiner_and_a_speaker_model_pickle():
    refiner = face.PupilRefiner.default()
    back = pickle.loads(pickle.dumps(refiner))
    assert back.stages == refiner.stages
    fs = 16000
    t = np.arange(fs) / fs
    rng = np.random.default_rng(1)

    def voice(pitch_hz):  # a harmonic buzz with a little noise: voiced frames for the MFCCs
        x = sum(np.sin(2 * np.pi * k * pitch_hz * t) / k for k in range(1, 12))
        return (0.2 * x / np.abs(x).max() + 0.01 * rng.standard_normal(fs)).astype(np.float32)

    utterances = [voice(p) for p in (110, 115, 220, 230)]
    speakers = audio.SpeakerRecognizer(components=2)
    speakers.fit(utterances, np.array([0, 0, 1, 1]), fs)
    back = pickle.loads(pickle.dumps(speakers))
    for x in (voice(112), voice(225)):
        a, b = speakers.recognize(x, fs), back.recognize(x, fs)
        assert a.label == b.label and a.probability == pytest.approx(b.probability, abs=1e-12)

