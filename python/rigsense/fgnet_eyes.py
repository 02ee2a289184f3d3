"""FG-NET's eyes (the data's eyes.csv): each photograph's true eye corners and pupils
(`true_eyes`, what scripts/eval-eyes scores against), and for training and cross-validating the
pupil refiner (scripts/train-pupil-refiner, scripts/cv-pupil-refiner) both eyes with the improved
IDO's centre in the region of the true corners as the start (protocol (a) of
docs/face-eyes.md). The data is read through a path, never copied."""
from __future__ import annotations

import csv
from pathlib import Path
from typing import List, Mapping, NamedTuple, Tuple

import numpy as np

__all__ = [
    "EyePhoto", "TrueEye", "ido_started_eyes", "true_eyes",
]


Point = Tuple[float, float]


class TrueEye(NamedTuple):
    outer: Point
    inner: Point
    pupil: Point


class EyePhoto(NamedTuple):
    subject: int
    image: str
    eyes: list  # [(gray, outer, inner, IDO start, true pupil)] for eye A then B: PupilRefiner.train's tuples
    pupil_distance_px: float


def true_eyes(row: Mapping[str, str]) -> Tuple[TrueEye, TrueEye]:
    """One row of eyes.csv (as csv.DictReader gives it) -> eye A's and eye B's true corners and
    pupil, image pixels. Eye A is the one on the image's left."""
    v = {k: float(x) for k, x in row.items() if k != "image"}
    return tuple(TrueEye((v[f"eye{side}_outer_x"], v[f"eye{side}_outer_y"]),
                         (v[f"eye{side}_inner_x"], v[f"eye{side}_inner_y"]),
                         (v[f"pupil{side}_x"], v[f"pupil{side}_y"])) for side in ("A", "B"))


def ido_started_eyes(fgnet_dir, first_subject: int = 1, last_subject: int = 66) -> List[EyePhoto]:
    """Every photograph of the subjects first..last in `fgnet_dir` (landmarks/fgnet: eyes.csv,
    images/), in eyes.csv's order."""
    import cv2

    from . import face

    fgnet_dir = Path(fgnet_dir)
    photos = []
    with open(fgnet_dir / "eyes.csv") as f:
        for row in csv.DictReader(f):
            subject = int(row["image"][:3])
            if not first_subject <= subject <= last_subject:
                continue
            gray = cv2.imread(str(fgnet_dir / "images" / row["image"]), cv2.IMREAD_GRAYSCALE)
            if gray is None:
                raise OSError(f"{fgnet_dir / 'images' / row['image']}: cannot read the image")
            truth = true_eyes(row)
            eyes = []
            for eye in truth:
                x, y, _, _ = face.eye_centre(gray, face.eye_region_from_corners(eye.outer, eye.inner))
                eyes.append((gray, eye.outer, eye.inner, (x, y), eye.pupil))
            distance = float(np.hypot(truth[0].pupil[0] - truth[1].pupil[0], truth[0].pupil[1] - truth[1].pupil[1]))
            photos.append(EyePhoto(subject, row["image"], eyes, distance))
    return photos
