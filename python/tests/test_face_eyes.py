"""rigsense.face eye centres (improved IDO eq 3-3, Daugman eq 3-1/3-2, Timm-Barth 2011):
the Python contract, a numpy oracle for the gradient objective, bad input, and FG-NET's true pupils."""
import csv
import math

import numpy as np
import pytest

from conftest import data_path
import rigsense
from rigsense import face


def synthetic_eye(centre=(81.3, 58.6), iris_radius=12.0, size=(120, 160), seed=3):
    """A bright elliptic eye opening on skin with a dark iris and pupil (4x supersampled), noise."""
    h, w = size
    s = 4
    # Only the pixels that reach the opening (x 50-110, y 48-72) differ from the skin: those are
    # supersampled (a 28 x 64 box, not the whole 120 x 160 image: the eyes were most of this file's time).
    x0, x1, y0, y1 = 49, min(113, w), 46, min(74, h)
    ys, xs = np.mgrid[y0 * s:y1 * s, x0 * s:x1 * s]
    u, v = (xs + 0.5) / s - 0.5, (ys + 0.5) / s - 0.5
    box = np.full(u.shape, 160.0)
    opening = ((u - 80) / 30) ** 2 + ((v - 60) / 12) ** 2 <= 1
    d = np.hypot(u - centre[0], v - centre[1])
    box[opening] = 215
    box[opening & (d <= iris_radius)] = 75
    box[opening & (d <= 0.4 * iris_radius)] = 35
    small = np.full((h, w), 160.0)
    small[y0:y1, x0:x1] = box.reshape(y1 - y0, s, x1 - x0, s).mean(axis=(1, 3))
    rng = np.random.default_rng(seed)
    return np.clip(small + rng.normal(0, 3, small.shape), 0, 255).astype(np.uint8)


def test_region_from_corners_contract():
    region = face.eye_region_from_corners((100.0, 200.0), (150.0, 200.0))
    assert len(region) == 4 and all(isinstance(v, int) for v in region)
    x, y, w, h = region
    assert abs(x + w / 2 - 125) <= 1 and abs(y + h / 2 - 196) <= 1  # 0.08 L above the midpoint
    assert abs(w - 35) <= 1 and abs(h - 22.5) <= 1
    with pytest.raises(ValueError, match="inner_xy"):
        face.eye_region_from_corners((10, 10), (10.2, 10))


def test_region_from_contour_matches_its_corners():
    contour = np.array([[100.0, 200], [124, 190], [150, 200], [126, 207]])
    region, height = face.eye_region_from_contour(contour)
    assert region == face.eye_region_from_corners((100.0, 200.0), (150.0, 200.0))
    assert height == pytest.approx(17.0)


@pytest.mark.parametrize("method", ["ido", "daugman", "gradient"])
def test_eye_centre_finds_synthetic_iris(method):
    centre = (81.3, 58.6)
    gray = synthetic_eye(centre)
    region = face.eye_region_from_corners((50.0, 60.0), (110.0, 60.0))
    x, y, radius, confidence = face.eye_centre(gray, region, method=method)
    assert math.hypot(x - centre[0], y - centre[1]) < 1.5
    assert 0 < confidence <= 1
    if method != "gradient":
        assert abs(radius - 12) < 2.0


def timm_barth_numpy(patch, threshold_std=0.3):
    """Independent numpy oracle of the gradient-means objective (native scale, no prior blur)."""
    patch = patch.astype(np.float64)
    gy, gx = np.gradient(patch)
    mag = np.hypot(gx, gy)
    keep = mag > mag.mean() + threshold_std * mag.std()
    ys, xs = np.nonzero(keep)
    ux, uy = gx[keep] / mag[keep], gy[keep] / mag[keep]
    h, w = patch.shape
    best, best_at = -1, None
    weight = 255 - patch
    for cy in range(h):
        for cx in range(w):
            dx, dy = xs - cx, ys - cy
            n = np.hypot(dx, dy)
            ok = n > 0
            dot = (dx[ok] * ux[ok] + dy[ok] * uy[ok]) / n[ok]
            value = np.sum(np.maximum(dot, 0) ** 2) / len(xs) * weight[cy, cx]
            if value > best:
                best, best_at = value, (cx, cy)
    return best_at


def test_gradient_method_matches_a_numpy_oracle():
    gray = synthetic_eye((78.0, 57.0), iris_radius=9.0)
    region = (60, 45, 36, 24)
    options = face.TimmBarthOptions()
    options.scaled_width_px = 0
    options.gradient_margin_per_region_width = 0.0
    options.weight_blur_sigma_px = 0.0
    options.subpixel = False
    x, y, _, _ = face.eye_centre(gray, region, method="gradient", options=options)
    ox, oy = timm_barth_numpy(gray[45:69, 60:96])
    assert (round(x) - 60, round(y) - 45) == (ox, oy)


def test_bad_input_raises_or_gives_zero_confidence():
    gray = np.full((80, 80), 128, np.uint8)
    x, y, r, c = face.eye_centre(gray, (20, 20, 30, 20))
    assert c == 0 and np.isfinite([x, y, r]).all()
    for region in [(-30, -30, 20, 20), (70, 70, 40, 40), (10, 10, 1, 1)]:
        assert np.isfinite(face.eye_centre(synthetic_eye(), region)[:3]).all()
    with pytest.raises(ValueError, match="gray"):
        face.eye_centre(np.zeros((10, 10, 3), np.uint8), (0, 0, 5, 5))
    with pytest.raises(ValueError, match="gray"):
        face.eye_centre(np.zeros((10, 10), np.float32), (0, 0, 5, 5))
    with pytest.raises(ValueError, match="method"):
        face.eye_centre(gray, (0, 0, 5, 5), method="hough")
    with pytest.raises(ValueError, match="unknown option"):
        face.eye_centre(gray, (0, 0, 5, 5), options={"centre_wieght": 1})
    with pytest.raises(ValueError, match="region"):
        face.eye_centre(gray, (0, 0, 5))
    with pytest.raises(ValueError, match="centre_weight"):
        face.eye_centre(gray, (0, 0, 5, 5), options={"centre_weight": -1.0})


def test_options_dict_and_object_agree():
    gray = synthetic_eye()
    region = face.eye_region_from_corners((50.0, 60.0), (110.0, 60.0))
    options = face.ImprovedIdoOptions()
    options.convolution = face.ConvolutionMode.fft
    a = face.eye_centre(gray, region, options=options)
    b = face.eye_centre(gray, region, options={"convolution": face.ConvolutionMode.direct})
    assert np.allclose(a, b, atol=1e-3)


def test_fgnet_true_pupils_subset():
    """Protocol (a) on every 10th photograph of the held-out subjects 034-066."""
    fgnet = data_path("landmarks/fgnet")
    import cv2

    with open(fgnet / "eyes.csv") as f:
        rows = [r for r in csv.DictReader(f) if int(r["image"][:3]) >= 34][::10]
    hits, midpoint_hits = 0, 0
    for row in rows:
        gray = cv2.imread(str(fgnet / "images" / row["image"]), cv2.IMREAD_GRAYSCALE)
        v = {k: float(x) for k, x in row.items() if k != "image"}
        errors, midpoint_errors = [], []
        for eye, outer, inner in (("A", "eyeA_outer", "eyeA_inner"), ("B", "eyeB_outer", "eyeB_inner")):
            o, i = (v[outer + "_x"], v[outer + "_y"]), (v[inner + "_x"], v[inner + "_y"])
            x, y, _, _ = face.eye_centre(gray, face.eye_region_from_corners(o, i))
            p = (v["pupil" + eye + "_x"], v["pupil" + eye + "_y"])
            errors.append(math.hypot(x - p[0], y - p[1]))
            midpoint_errors.append(math.hypot((o[0] + i[0]) / 2 - p[0], (o[1] + i[1]) / 2 - p[1]))
        iod = math.hypot(v["pupilA_x"] - v["pupilB_x"], v["pupilA_y"] - v["pupilB_y"])
        hits += max(errors) / iod <= 0.05
        midpoint_hits += max(midpoint_errors) / iod <= 0.05
    assert len(rows) >= 30
    # measured 36 of 39 (92.3 %); without the position prior (min_contrast 0.02) 33 of 39
    assert hits / len(rows) >= 0.88, f"{hits} of {len(rows)}"
    assert hits > midpoint_hits


def test_eye_cascade_path_is_loaded_once_and_bad_paths_name_themselves():
    """eye_centres_in_face with the eye cascade: repeated calls (one cached cascade per thread and
    path) give the same centres as the first, near the true pupils; a missing file is a FileError
    naming it, and the next call with a good path works."""
    import os

    import cv2

    eye_cascade = "/usr/share/opencv4/haarcascades/haarcascade_eye.xml"
    if not os.path.exists(eye_cascade):
        pytest.skip(f"{eye_cascade} absent (Debian's opencv-data)")
    fgnet = data_path("landmarks/fgnet")
    with open(fgnet / "eyes.csv") as f:
        rows = [r for r in csv.DictReader(f) if int(r["image"][:3]) >= 34][::40]
    checked = near = 0
    for row in rows:
        gray = cv2.imread(str(fgnet / "images" / row["image"]), cv2.IMREAD_GRAYSCALE)
        faces = face.detect_faces(gray)
        if not faces:
            continue
        box = max(faces, key=lambda b: b[2] * b[3])[:4]
        first = face.eye_centres_in_face(gray, box, eye_cascade_path=eye_cascade)
        assert face.eye_centres_in_face(gray, box, eye_cascade_path=eye_cascade) == first
        v = {k: float(x) for k, x in row.items() if k != "image"}
        iod = math.hypot(v["pupilA_x"] - v["pupilB_x"], v["pupilA_y"] - v["pupilB_y"])
        truth = sorted([(v["pupilA_x"], v["pupilA_y"]), (v["pupilB_x"], v["pupilB_y"])])  # image-left first
        errors = [math.hypot(c[0] - t[0], c[1] - t[1]) / iod for c, t in zip(first, truth)]
        near += max(errors) <= 0.10
        checked += 1
    assert checked >= 7  # 8 of the 10 photographs have an alt2 face
    assert near >= 0.8 * checked, f"{near} of {checked} within 0.10 IOD"  # measured 8 of 8
    gray = np.full((200, 200), 128, np.uint8)
    with pytest.raises(rigsense.FileError, match="no_such_cascade.xml"):
        face.eye_centres_in_face(gray, (20, 20, 160, 160), eye_cascade_path="/nonexistent/no_such_cascade.xml")
    x, y, _, _ = face.eye_centres_in_face(gray, (20, 20, 160, 160), eye_cascade_path=eye_cascade)[0]
    assert math.isfinite(x) and math.isfinite(y)


def _refiner_eyes(count, seed, bias_px=3.0):
    """Synthetic eyes (corners at x = 50 and 110 on y = 60) with the iris somewhere in the opening,
    every other one mirrored (the image-right eye), and a start 3 px towards the inner corner."""
    rng = np.random.default_rng(seed)
    eyes = []
    for k in range(count):
        truth = (80 + rng.uniform(-9, 9), 60 + rng.uniform(-3, 3))
        gray = synthetic_eye(centre=truth, seed=int(rng.integers(1 << 30)))
        outer, inner = (50.0, 60.0), (110.0, 60.0)
        if k % 2:
            gray = np.ascontiguousarray(gray[:, ::-1])
            truth, outer, inner = (159 - truth[0], truth[1]), (109.0, 60.0), (49.0, 60.0)
        along = np.sign(inner[0] - outer[0])
        start = (truth[0] + along * bias_px + rng.normal(0, 1), truth[1] + rng.normal(0, 1))
        eyes.append((gray, outer, inner, start, truth))
    return eyes


def test_pupil_refiner_learns_a_known_displacement_and_round_trips(tmp_path):
    # 8 px HOG cells (421 features, not 2365: a fifth of the training time): the binding's training
    # and round trip are what this checks; the C++ test checks the default geometry's accuracy.
    options = face.PupilRefinerTrainingOptions()
    options.starts_per_eye = 3
    geometry = options.geometry
    geometry.hog_cell_px = 8
    options.geometry = geometry
    refiner = face.PupilRefiner.train(_refiner_eyes(160, 1), options)
    assert refiner.trained and refiner.stages == 2 and refiner.geometry.hog_cell_px == 8
    test = _refiner_eyes(30, 2)
    before = np.mean([math.dist(start, truth) for _, _, _, start, truth in test])
    after = np.mean([math.dist(refiner.refine(g, o, i, s), t) for g, o, i, s, t in test])
    assert before > 2.4 and after < 0.35 * before, (before, after)
    path = tmp_path / "pupil.rsm"
    refiner.save(str(path))
    loaded = face.PupilRefiner.load(str(path))
    g, o, i, s, _ = test[0]
    assert loaded.refine(g, o, i, s) == refiner.refine(g, o, i, s)
    path.write_bytes(path.read_bytes()[:-100])
    with pytest.raises(rigsense.FileError, match="pupil.rsm"):
        face.PupilRefiner.load(str(path))


def test_pupil_refiner_trains_from_a_sequence_that_makes_its_eyes_on_access():
    """A dataset class whose __getitem__ builds each eye (a fresh tuple and a fresh image, as one
    that loads from disk would) trains the same model as the list of those eyes. The binding once
    held each item by a bare handle and each image by a view whose owner it let go: a use after
    free on such a sequence. The strided images (the mirrored eyes as views) are copied."""

    class LazyEyes:
        def __init__(self, count, seed):
            self.count, self.seed = count, seed

        def __len__(self):
            return self.count

        def __getitem__(self, k):
            if not 0 <= k < self.count:
                raise IndexError(k)
            gray, outer, inner, start, truth = _refiner_eyes(k + 1, self.seed)[k]
            return (gray.copy()[:, ::-1][:, ::-1], outer, inner, start, truth)  # fresh, and a view

    options = {"starts_per_eye": 2, "stages": 1}
    lazy = face.PupilRefiner.train(LazyEyes(12, 7), options)
    listed = face.PupilRefiner.train(_refiner_eyes(12, 7), options)
    g, o, i, s, _ = _refiner_eyes(3, 8)[2]
    assert lazy.refine(g, o, i, s) == listed.refine(g, o, i, s)
    with pytest.raises(ValueError, match="eyes: each must be .* got a float64"):
        face.PupilRefiner.train(np.zeros(3))


def test_pupil_refiner_bad_input_is_named():
    gray = np.full((60, 80), 128, np.uint8)
    with pytest.raises(ValueError, match="refiner"):
        face.PupilRefiner().refine(gray, (10, 30), (50, 30), (30, 30))
    refiner = face.PupilRefiner.train(_refiner_eyes(20, 3), {"starts_per_eye": 2, "stages": 1})
    with pytest.raises(ValueError, match="corners"):
        refiner.refine(gray, (10, 30), (10.5, 30), (30, 30))
    with pytest.raises(ValueError, match="start"):
        refiner.refine(gray, (10, 30), (50, 30), (float("nan"), 30))
    with pytest.raises(ValueError, match="gray"):
        refiner.refine(np.zeros((4, 4, 3), np.uint8), (10, 30), (50, 30), (30, 30))
    with pytest.raises(ValueError, match="ridge"):
        face.PupilRefiner.train(_refiner_eyes(4, 4), {"ridge": 0.0})
    with pytest.raises(ValueError, match="unknown option 'stage'"):
        face.PupilRefiner.train(_refiner_eyes(4, 4), {"stage": 1})
    with pytest.raises(ValueError, match="eyes"):
        face.PupilRefiner.train([(gray, (10, 30), (50, 30))])


def test_committed_pupil_refiner_raises_the_ido_on_unseen_subjects():
    """PupilRefiner.default() (trained on FG-NET 001-050) on every 4th photograph of 051-066."""
    fgnet = data_path("landmarks/fgnet")
    import cv2

    refiner = face.PupilRefiner.default()
    assert refiner.stages == 2
    with open(fgnet / "eyes.csv") as f:
        rows = [r for r in csv.DictReader(f) if int(r["image"][:3]) >= 51][::4]
    ido_hits = refined_hits = 0
    for row in rows:
        gray = cv2.imread(str(fgnet / "images" / row["image"]), cv2.IMREAD_GRAYSCALE)
        v = {k: float(x) for k, x in row.items() if k != "image"}
        iod = math.dist((v["pupilA_x"], v["pupilA_y"]), (v["pupilB_x"], v["pupilB_y"]))
        e_ido = e_refined = 0.0
        for side in ("A", "B"):
            outer, inner = (v[f"eye{side}_outer_x"], v[f"eye{side}_outer_y"]), (v[f"eye{side}_inner_x"], v[f"eye{side}_inner_y"])
            truth = (v[f"pupil{side}_x"], v[f"pupil{side}_y"])
            x, y, _, _ = face.eye_centre(gray, face.eye_region_from_corners(outer, inner))
            e_ido = max(e_ido, math.dist((x, y), truth) / iod)
            e_refined = max(e_refined, math.dist(refiner.refine(gray, outer, inner, (x, y)), truth) / iod)
        ido_hits += e_ido <= 0.05
        refined_hits += e_refined <= 0.05
    assert len(rows) == 44
    # measured: the IDO 38 of 44, refined 41
    assert refined_hits >= ido_hits + 2 and refined_hits >= 40, (ido_hits, refined_hits)


def test_fgnet_eyes_for_the_refiner_tools(tmp_path):
    """rigsense.fgnet_eyes (scripts/train-pupil-refiner, scripts/cv-pupil-refiner): two eyes per
    photograph, each the tuple PupilRefiner.train takes, the start the IDO's centre in the true
    corners' region; the true pupils are eyes.csv's; a photograph that cannot be read is an
    OSError naming it."""
    import shutil

    from rigsense.fgnet_eyes import ido_started_eyes, true_eyes

    fgnet = data_path("landmarks/fgnet")
    photos = ido_started_eyes(fgnet, 2, 3)
    with open(fgnet / "eyes.csv") as f:
        rows = {r["image"]: r for r in csv.DictReader(f) if r["image"][:3] in ("002", "003")}
    assert [p.image for p in photos] == list(rows) and {p.subject for p in photos} == {2, 3}
    for photo in photos[:4]:
        row = {k: float(v) for k, v in rows[photo.image].items() if k != "image"}
        assert len(photo.eyes) == 2
        for (gray, outer, inner, start, truth), side, true_eye in zip(photo.eyes, "AB", true_eyes(rows[photo.image])):
            assert truth == (row[f"pupil{side}_x"], row[f"pupil{side}_y"]) == true_eye.pupil
            assert outer == (row[f"eye{side}_outer_x"], row[f"eye{side}_outer_y"]) == true_eye.outer
            assert inner == (row[f"eye{side}_inner_x"], row[f"eye{side}_inner_y"]) == true_eye.inner
            assert start == face.eye_centre(gray, face.eye_region_from_corners(outer, inner))[:2]
        assert photo.pupil_distance_px == pytest.approx(np.hypot(row["pupilA_x"] - row["pupilB_x"],
                                                                 row["pupilA_y"] - row["pupilB_y"]))
    assert face.PupilRefiner.train([e for p in photos for e in p.eyes]).stages == 2

    (tmp_path / "images").mkdir()
    shutil.copy(fgnet / "eyes.csv", tmp_path / "eyes.csv")
    with pytest.raises(OSError, match=next(iter(rows))):
        ido_started_eyes(tmp_path, 2, 2)


def test_eye_centre_is_a_named_result_that_unpacks_as_the_old_tuple():
    """Issue 29: `success` and named fields; callers of the (x, y, radius, confidence) tuple keep working."""
    gray = synthetic_eye()
    region = face.eye_region_from_corners((50.0, 60.0), (110.0, 60.0))
    result = face.eye_centre(gray, region)
    assert isinstance(result, face.EyeCentreResult)
    assert result.success and bool(result) and result.message == ""
    x, y, radius, confidence = result
    assert (x, y, radius, confidence) == (result.x, result.y, result.radius_px, result.confidence)
    assert result == (x, y, radius, confidence) and tuple(result) == (x, y, radius, confidence)
    assert len(result) == 4 and result[0] == x and result[-1] == confidence and result[:2] == result.centre_px
    assert hash(result) == hash((x, y, radius, confidence))
    assert "EyeCentreResult(success=True" in repr(result)
    miss = face.eye_centre(np.full((80, 80), 128, np.uint8), (20, 20, 30, 20))
    assert not miss.success and not miss and miss.confidence == 0 and "no eye centre" in miss.message
    assert (miss.x, miss.y) == (34.5, 29.5)  # the region's centre (pixel centres), never NaN
    left, right = face.eye_centres_in_face(gray, (40, 20, 80, 80))
    assert isinstance(left, face.EyeCentreResult) and isinstance(right, face.EyeCentreResult)
    (ax, ay, _, _), (bx, by, _, _) = left, right
    assert (ax, ay, bx, by) == (left.x, left.y, right.x, right.y)


def test_eye_centre_results_pickle():
    import pickle
    gray = synthetic_eye()
    for result in (face.eye_centre(gray, face.eye_region_from_corners((50.0, 60.0), (110.0, 60.0))),
                   face.eye_centre(np.full((80, 80), 128, np.uint8), (20, 20, 30, 20))):
        back = pickle.loads(pickle.dumps(result))
        assert isinstance(back, face.EyeCentreResult) and back == result and back.success == result.success


def test_eye_region_from_contour_takes_opencvs_layout():
    contour = np.array([[100.0, 200], [124, 190], [150, 200], [126, 207]])
    assert face.eye_region_from_contour(contour.reshape(-1, 1, 2)) == face.eye_region_from_contour(contour)
    with pytest.raises(ValueError, match=r"^contour_xy: must have shape \(N, 2\) or \(N, 1, 2\), got \(4, 3\)$"):
        face.eye_region_from_contour(np.zeros((4, 3)))
