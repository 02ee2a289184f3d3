"""LBP kernels against scikit-image (the oracle named by issue 7) and the Python contract."""
import numpy as np
import pytest
from skimage.feature import local_binary_pattern

from rigsense import _face_lbp as lbp_module  # the extension itself: rigsense.face also needs the other face modules

try:
    import rigsense.face as face
except ImportError:  # another face extension is not built; the LBP API is the same object
    face = lbp_module


@pytest.mark.parametrize("neighbours,radius", [(8, 1.0), (8, 2.0), (16, 2.0), (12, 1.5), (4, 1.0)])
@pytest.mark.parametrize("value_range", [256, 5])  # 5: many ties
def test_circular_codes_equal_scikit_image(neighbours, radius, value_range):
    rng = np.random.default_rng(neighbours * 100 + value_range)
    image = rng.integers(0, value_range, size=(45, 52)).astype(np.uint8)
    for ours, theirs in [("u2", "nri_uniform"), ("riu2", "uniform"), ("default", "default")]:
        expected = local_binary_pattern(image, neighbours, radius, theirs).astype(np.int32)
        got = face.lbp(image, method=ours, neighbours=neighbours, radius=radius)
        assert got.dtype == np.int32 and got.shape == image.shape
        np.testing.assert_array_equal(got, expected, err_msg=f"{ours} P={neighbours} R={radius}")


def test_float_images_equal_scikit_image():
    rng = np.random.default_rng(1)
    image = rng.random((30, 33)).astype(np.float64)
    np.testing.assert_array_equal(face.lbp(image, method="u2", radius=2.0),
                                  local_binary_pattern(image, 8, 2.0, "nri_uniform").astype(np.int32))


def test_basic_operator_equals_a_direct_loop():
    rng = np.random.default_rng(2)
    image = rng.integers(0, 6, size=(20, 17)).astype(np.uint8)
    padded = np.pad(image.astype(int), 1)
    offsets = [(0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (1, 0), (1, 1)]
    expected = np.zeros(image.shape, np.int32)
    for p, (dr, dc) in enumerate(offsets):
        neighbour = padded[1 + dr:1 + dr + image.shape[0], 1 + dc:1 + dc + image.shape[1]]
        expected |= (neighbour >= image).astype(np.int32) << p
    np.testing.assert_array_equal(face.lbp(image, method="basic"), expected)


def scikit_histogram(image, grid, method="nri_uniform", P=8, R=1.0, bins=59):
    codes = local_binary_pattern(image, P, R, method).astype(int)
    rows, cols = image.shape
    cells = []
    for a in range(grid[0]):
        for b in range(grid[1]):
            cell = codes[a * rows // grid[0]:(a + 1) * rows // grid[0], b * cols // grid[1]:(b + 1) * cols // grid[1]]
            cells.append(np.bincount(cell.ravel(), minlength=bins) / cell.size)
    return np.concatenate(cells)


def test_histogram_contract_and_values():
    rng = np.random.default_rng(3)
    gray = rng.integers(0, 256, size=(112, 92)).astype(np.uint8)
    h = face.lbp_histogram(gray, grid=(8, 8), method="u2")
    assert h.dtype == np.float32 and h.ndim == 1 and h.shape == (8 * 8 * 59,)
    np.testing.assert_allclose(h, scikit_histogram(gray, (8, 8)), rtol=0, atol=1e-6)
    assert face.lbp_histogram(gray, grid=(8, 8), method="basic").shape == (8 * 8 * 256,)
    r = face.lbp_histogram(gray, grid=(4, 3), method="riu2")
    assert r.shape == (4 * 3 * 10,)
    np.testing.assert_allclose(r, scikit_histogram(gray, (4, 3), "uniform", bins=10), atol=1e-6)


def test_distances():
    a = np.array([1, 0, 2, 3], np.float32)
    b = np.array([0, 0, 2, 1], np.float32)
    assert face.chi_square_distance(a, b) == pytest.approx(2.0)
    assert face.histogram_intersection(a, b) == pytest.approx(3.0)


@pytest.mark.parametrize("image", [np.zeros((0, 0), np.uint8), np.zeros((1, 1), np.uint8),
                                   np.zeros((2, 9), np.uint8), np.zeros((8, 8, 3), np.uint8),
                                   np.zeros((8, 8), np.int32)])
def test_bad_images_raise_value_error_naming_image(image):
    with pytest.raises(ValueError, match="image"):
        face.lbp_histogram(image)


def test_grid_larger_than_image_and_bad_method():
    with pytest.raises(ValueError, match="grid"):
        face.lbp_histogram(np.zeros((10, 10), np.uint8), grid=(11, 2))
    with pytest.raises(ValueError, match="method"):
        face.lbp(np.zeros((10, 10), np.uint8), method="fancy")


def test_labels_may_be_a_list_and_bad_labels_are_named():
    rng = np.random.default_rng(2)
    X = np.abs(rng.standard_normal((12, 8)))
    labels = [0, 1] * 6
    assert np.array_equal(face.SvmClassifier().fit(X, labels).predict(X),
                          face.SvmClassifier().fit(X, np.array(labels)).predict(X))
    with pytest.raises(ValueError, match="^y: must hold integer labels"):
        face.KnnClassifier().fit(X, [0.5] * 12)
