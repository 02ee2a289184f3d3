"""FG-NET's eyes for training and cross-validating the pupil refiner (scripts/train-pupil-refiner,
scripts/cv-pupil-refiner): each photograph's two eyes with their true corners and pupils (the
data's eyes.csv), and the improved IDO's centre in the region of the true corners as the start
(protocol (a) of docs/eyes-and-gaze.md). The data is read through a path, never copied."""
from __future__ import annotations

import csv
from pathlib import Path
from typing import List, NamedTuple, Tuple

import numpy as np

Point = Tuple[float, float]


class EyePhoto(NamedTuple):
    subject: int
    image: str
    eyes: list  # [(gray, outer, inner, IDO start, true pupil)] for eye A then B: PupilRefiner.train's tuples
    pupil_distance_px: float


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
            v = {k: float(x) for k, x in row.items() if k != "image"}
            eyes = []
            for side in ("A", "B"):
                outer = (v[f"eye{side}_outer_x"], v[f"eye{side}_outer_y"])
                inner = (v[f"eye{side}_inner_x"], v[f"eye{side}_inner_y"])
                x, y, _, _ = face.eye_centre(gray, face.eye_region_from_corners(outer, inner))
                eyes.append((gray, outer, inner, (x, y), (v[f"pupil{side}_x"], v[f"pupil{side}_y"])))
            distance = float(np.hypot(v["pupilA_x"] - v["pupilB_x"], v["pupilA_y"] - v["pupilB_y"]))
            photos.append(EyePhoto(subject, row["image"], eyes, distance))
    return photos
