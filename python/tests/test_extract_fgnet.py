"""rigsense-extract on FG-NET photographs (an image folder) gives, photograph by photograph, the
landmarks and eye centres of the library's own evaluation chain (scripts/eval-eyes --protocol l:
CheckedFaceDetector's first face, else frontalface_default's largest, SDM landmarks, the improved
IDO in the regions of the landmarks' eye corners, the committed pupil refiner), and so the same
figures (share of photographs with e <= 0.05 / 0.10 of the inter-pupil distance).

A subset (every 6th photograph of the unseen subjects 051-066) keeps it short; the folder is made
of symbolic links in a temporary folder (the data is never copied)."""
import csv
import subprocess
import sys

import numpy as np
import pytest

from conftest import app_path, data_path

SUBSET_STEP = 6


@pytest.fixture(autouse=True)
def built_command():
    """Skips (naming it) when rigsense-extract is not built; python -m rigsense.extract runs it."""
    return app_path("rigsense-extract")


def reference_chain(face, gray, detectors, landmarks, refiner):
    """eval-eyes protocol (l) on one photograph: (68x2 landmarks, [eye A, eye B] refined centres,
    [eye A, eye B] IDO success) or None without a face."""
    faces = []
    for detector in detectors:
        faces = detector.detect(gray)
        if faces:
            break
    if not faces:
        return None
    if len(faces[0]) == 6:  # CheckedFaceDetector: by evidence, the largest first
        faces = faces[:1]
    x, y, w, h = max(faces, key=lambda b: b[2] * b[3])[:4]
    points = np.asarray(landmarks.fit(gray, (x, y, w, h)))
    centres, found = [], []
    for outer, inner in ((27, 29), (32, 34)):
        o, i = tuple(points[outer]), tuple(points[inner])
        cx, cy, _, confidence = face.eye_centre(gray, face.eye_region_from_corners(o, i))
        centres.append(refiner.refine(gray, o, i, (cx, cy)))
        found.append(confidence > 0)
    return points, np.array(centres), found


def shares(errors):
    worse = np.max(np.asarray(errors, dtype=float), axis=1)
    return [float(np.mean(worse <= t)) for t in (0.05, 0.10)]


def test_extract_matches_the_evaluation_chain_on_fgnet(tmp_path):
    import cv2

    from rigsense import face
    from rigsense.fgnet_eyes import true_eyes

    fgnet = data_path("landmarks/fgnet")
    with open(fgnet / "eyes.csv") as f:
        rows = [r for r in csv.DictReader(f) if int(r["image"][:3]) >= 51][::SUBSET_STEP]
    photos = tmp_path / "fgnet"
    photos.mkdir()
    for row in rows:
        (photos / row["image"]).symlink_to(fgnet / "images" / row["image"])

    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "rigsense.extract", str(photos), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    csv_files = sorted(out.glob("*.csv"))
    assert [p.name for p in csv_files] == ["fgnet.csv"]
    with open(csv_files[0]) as f:
        table = list(csv.DictReader(f))
    for column in ["frame", "face_id", "success", "confidence", "pose_Rx", "pose_Ry", "pose_Rz", "eye_left_x",
                   "eye_left_y", "eye_right_x", "eye_right_y", "gaze_yaw_deg", "gaze_pitch_deg"] + \
            [f"x_{i}" for i in range(68)] + [f"y_{i}" for i in range(68)]:
        assert column in table[0], column
    by_image = {r["source"]: r for r in table}
    assert sorted(by_image) == sorted(r["image"] for r in rows), "one row per photograph"

    fallback = face.FaceDetectorOptions()
    fallback.cascade = "haarcascade_frontalface_default.xml"
    detectors = [face.CheckedFaceDetector(), face.FaceDetector(fallback)]
    landmarks = face.LandmarkDetector.default()
    refiner = face.PupilRefiner.default()
    ours, theirs = [], []
    for row in rows:
        gray = cv2.imread(str(fgnet / "images" / row["image"]), cv2.IMREAD_GRAYSCALE)
        truth = true_eyes(row)
        pa, pb = np.array(truth[0].pupil), np.array(truth[1].pupil)
        iod = np.linalg.norm(pa - pb)
        expected = reference_chain(face, gray, detectors, landmarks, refiner)
        got = by_image[row["image"]]
        if expected is None:
            assert got["success"] == "0" and got["face_id"] == "-1", row["image"]
            ours.append((np.inf, np.inf))
            theirs.append((np.inf, np.inf))
            continue
        points, centres, found = expected
        assert got["success"] == "1", row["image"]
        xy = np.array([[float(got[f"x_{i}"]), float(got[f"y_{i}"])] for i in range(68)])
        np.testing.assert_allclose(xy, points, atol=1e-4, err_msg=row["image"])
        eyes = []
        for side, centre, ok in (("left", centres[0], found[0]), ("right", centres[1], found[1])):
            assert got[f"eye_{side}_success"] == ("1" if ok else "0"), (row["image"], side)
            if ok:
                xy_eye = np.array([float(got[f"eye_{side}_x"]), float(got[f"eye_{side}_y"])])
                np.testing.assert_allclose(xy_eye, centre, atol=1e-4, err_msg=(row["image"], side))
                eyes.append(xy_eye)
            else:
                eyes.append(np.array([np.inf, np.inf]))
        ours.append((np.linalg.norm(eyes[0] - pa) / iod, np.linalg.norm(eyes[1] - pb) / iod))
        theirs.append((np.linalg.norm(centres[0] - pa) / iod, np.linalg.norm(centres[1] - pb) / iod))
    assert shares(ours) == shares(theirs)
    print(f"{len(rows)} photographs: e <= 0.05 / 0.10 in {100 * shares(ours)[0]:.1f} / {100 * shares(ours)[1]:.1f} %")
