"""SvmClassifier / KnnClassifier: the issue's Python contract, scikit-learn as the peer, bad input."""
import numpy as np
import pytest
from sklearn.svm import SVC

from rigsense import _face_lbp as lbp_module

try:
    import rigsense.face as face
except ImportError:
    face = lbp_module


def blobs(seed, per_class=25, dims=16):
    rng = np.random.default_rng(seed)
    centres = rng.random((3, dims)) * 2
    X = np.vstack([np.abs(c + 0.15 * rng.standard_normal((per_class, dims))) for c in centres]).astype(np.float32)
    y = np.repeat([3, 7, 9], per_class)
    return X, y


@pytest.mark.parametrize("kernel", ["linear", "rbf", "chi2"])
def test_contract_fit_predict_proba(kernel):
    X, y = blobs(0)
    Xt, yt = blobs(0)  # same centres; new noise below
    Xt = np.abs(Xt + 0.05 * np.random.default_rng(1).standard_normal(Xt.shape)).astype(np.float32)
    svm = face.SvmClassifier(kernel=kernel, C=1.0)
    assert svm.fit(X, y) is svm
    labels = svm.predict(Xt)
    assert labels.shape == (len(Xt),) and set(labels) <= {3, 7, 9}
    assert (labels == yt).mean() >= 0.95
    p = svm.predict_proba(Xt)
    assert p.shape == (len(Xt), 3)
    np.testing.assert_allclose(p.sum(axis=1), 1.0, atol=1e-9)
    np.testing.assert_array_equal(svm.classes_, [3, 7, 9])


def test_linear_and_rbf_votes_agree_with_scikit_learn():
    X, y = blobs(2)
    rng = np.random.default_rng(3)
    Xt = (X + 0.6 * rng.standard_normal(X.shape)).astype(np.float32)  # hard enough to make mistakes
    for kernel, gamma in [("linear", 0.0), ("rbf", 0.05)]:
        ours = face.SvmClassifier(kernel=kernel, C=0.5, gamma=gamma, probability=False).fit(X, y).predict(Xt)
        peer = SVC(kernel=kernel, C=0.5, gamma=gamma if gamma else "scale").fit(X, y).predict(Xt)
        assert (ours == peer).mean() >= 0.97, kernel  # same libsvm solver; only tolerances differ


def test_save_load_round_trip_and_corrupt_file(tmp_path):
    X, y = blobs(4)
    svm = face.SvmClassifier(kernel="chi2").fit(X, y)
    path = tmp_path / "model.svm"
    svm.save(str(path))
    loaded = face.SvmClassifier.load(str(path))
    np.testing.assert_array_equal(loaded.predict(X), svm.predict(X))
    np.testing.assert_array_equal(loaded.predict_proba(X), svm.predict_proba(X))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])
    with pytest.raises(OSError, match="truncated|corrupt|ends"):
        face.SvmClassifier.load(str(path))
    path.write_bytes(b"garbage\n" * 10)
    with pytest.raises(OSError):
        face.SvmClassifier.load(str(path))


def test_bad_training_input():
    X, y = blobs(5)
    with pytest.raises(ValueError, match="two classes"):
        face.SvmClassifier().fit(X, np.zeros(len(X), int))
    with pytest.raises(ValueError, match="y"):
        face.SvmClassifier().fit(X, y.astype(float))
    with pytest.raises(ValueError, match="X"):
        face.SvmClassifier().fit(X[0], y[:1])
    with pytest.raises(ValueError, match="kernel"):
        face.SvmClassifier(kernel="poly")
    with pytest.raises(ValueError, match="C"):
        face.SvmClassifier(C=0)
    with pytest.raises(ValueError, match="not trained"):
        face.SvmClassifier().predict(X)


def test_knn_matches_brute_force_chi2():
    X, y = blobs(6)
    rng = np.random.default_rng(7)
    Q = np.abs(X + 0.3 * rng.standard_normal(X.shape)).astype(np.float32)
    knn = face.KnnClassifier(k=1, distance="chi2").fit(X, y)
    d = ((Q[:, None, :] - X[None, :, :]) ** 2 / np.maximum(Q[:, None, :] + X[None, :, :], 1e-30)).sum(-1)
    np.testing.assert_array_equal(knn.predict(Q), y[d.argmin(axis=1)])
    p = face.KnnClassifier(k=5).fit(X, y).predict_proba(Q)
    np.testing.assert_allclose(p.sum(axis=1), 1.0)


def test_grid_search_and_cross_validation_are_deterministic():
    X, y = blobs(8)
    X = (X + 0.5 * np.random.default_rng(9).standard_normal(X.shape)).astype(np.float32)
    folds = face.stratified_folds(y, 5, 1)
    np.testing.assert_array_equal(folds, face.stratified_folds(y, 5, 1))
    assert np.bincount(folds).tolist() == [15] * 5
    result = face.svm_grid_search(X, y, folds, Cs=[0.001, 1.0, 100.0], gammas=[0.05, 0.5], kernel="rbf")
    assert len(result["cells"]) == 6
    assert result["accuracy"] == max(cell[2] for cell in result["cells"])
    best = face.svm_cross_validation_accuracy(X, y, folds, kernel="rbf", C=result["C"], gamma=result["gamma"])
    assert best == result["accuracy"]
