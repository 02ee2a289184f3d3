"""Face detectors side by side on real photographs (docs/face-frontend.md, "Neural face detector"):
OpenCV's alt2 Haar cascade (FaceDetector), the cascade pair (CheckedFaceDetector) and BlazeFace
(NeuralFaceDetector, short and full range), each on the same images, one core.

- FG-NET (../shared/data/landmarks/fgnet, 790 photographs of 82 people aged 0-69, one annotated
  face each): a detection is right when its box holds both true pupils. Per detector: photographs
  where some detection is right ("found"), where the first detection (the one the chain uses:
  the cascades' largest, the network's best scored) is right, and the detections that hold no
  pupil pair ("other boxes": false alarms, or another face in the photograph).
- People (../shared/data/people, 44 annotated people in 23 photographs, crowds among them): a
  person's face is found when a detection box holds the person's annotated head point (as
  rigsense.eval_body_pose defines it) and is at most three head segments wide; the people facing
  away count as misses for every detector alike. "Other boxes" are detections that hold no
  annotated head point (some are unannotated faces in a crowd).

Command line (scripts/eval-face-detection)::

    /usr/bin/python3 -m rigsense.eval_face_detection [--data ../shared/data] [--subjects 51-66]
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import os
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["DetectorScore", "detectors", "evaluate_fgnet", "evaluate_people", "main"]


@dataclasses.dataclass
class DetectorScore:
    name: str
    images: int = 0
    truths: int = 0
    found: int = 0
    first_right: int = 0
    other_boxes: int = 0
    seconds: list = dataclasses.field(default_factory=list)

    def row(self) -> str:
        ms = 1000 * float(np.median(self.seconds)) if self.seconds else float("nan")
        return (f"| {self.name} | {self.found} / {self.truths} ({100 * self.found / max(self.truths, 1):.1f} %) "
                f"| {self.first_right} ({100 * self.first_right / max(self.truths, 1):.1f} %) "
                f"| {self.other_boxes} | {ms:.1f} |")


def detectors(which=("alt2", "checked", "blazeface_short", "blazeface_full")):
    """name -> function(bgr) -> list of (x, y, w, h) boxes, the chain's first face first."""
    from . import face

    out = {}
    for name in which:
        if name == "alt2":
            d = face.FaceDetector()

            def run(bgr, d=d):  # the landmark tool's rule: the largest face first
                boxes = [f.box for f in d.detect(bgr)]
                return sorted(boxes, key=lambda b: -b[2] * b[3])
        elif name == "checked":
            d = face.CheckedFaceDetector()

            def run(bgr, d=d):
                return [f.box for f in d.detect(bgr)]
        elif name.startswith("blazeface"):
            model = "short_range" if name.startswith("blazeface_short") else "full_range"
            options = face.NeuralFaceDetectorOptions()
            options.model = model
            options.tiles = name.endswith("_tiles")
            d = face.NeuralFaceDetector(options)

            def run(bgr, d=d):
                return [f.box for f in d.detect(bgr)]
        else:
            raise ValueError(f"unknown detector {name!r}")
        out[name] = run
    return out


def _holds(box, x, y) -> bool:
    bx, by, bw, bh = box
    return bx <= x <= bx + bw and by <= y <= by + bh


def _timed(run, bgr, score: DetectorScore):
    start = time.perf_counter()
    boxes = run(bgr)
    score.seconds.append(time.perf_counter() - start)
    return boxes


def evaluate_fgnet(fgnet_dir, runs, first_subject=1, last_subject=66):
    import cv2

    fgnet_dir = Path(fgnet_dir)
    scores = {name: DetectorScore(name) for name in runs}
    with open(fgnet_dir / "eyes.csv") as f:
        rows = [r for r in csv.DictReader(f) if first_subject <= int(r["image"][:3]) <= last_subject]
    for row in rows:
        bgr = cv2.imread(str(fgnet_dir / "images" / row["image"]), cv2.IMREAD_COLOR)
        if bgr is None:
            raise OSError(f"{fgnet_dir / 'images' / row['image']}: cannot read the image")
        pupils = [(float(row["pupilA_x"]), float(row["pupilA_y"])), (float(row["pupilB_x"]), float(row["pupilB_y"]))]
        for name, run in runs.items():
            s = scores[name]
            boxes = _timed(run, bgr, s)
            right = [all(_holds(b, *p) for p in pupils) for b in boxes]
            s.images += 1
            s.truths += 1
            s.found += any(right)
            s.first_right += bool(right and right[0])
            s.other_boxes += sum(not r for r in right)
    return scores


def evaluate_people(people_dir, runs):
    import cv2

    from . import eval_body_pose as ebp

    scores = {name: DetectorScore(name) for name in runs}
    for image in ebp.load(Path(people_dir)):
        bgr = cv2.imread(str(image.path), cv2.IMREAD_COLOR)
        if bgr is None:
            raise OSError(f"{image.path}: cannot read the image")
        heads = [(p.joints["head"], p.head_size) for p in image.people if "head" in p.joints]
        for name, run in runs.items():
            s = scores[name]
            boxes = _timed(run, bgr, s)
            s.images += 1
            s.truths += len(heads)
            used = set()
            for (hx, hy), size in heads:
                match = next((i for i, b in enumerate(boxes)
                              if i not in used and _holds(b, hx, hy) and b[2] <= 3 * size), None)
                if match is not None:
                    used.add(match)
                    s.found += 1
                    s.first_right += match == 0
            s.other_boxes += sum(1 for b in boxes if not any(_holds(b, *h) for h, _ in heads))
    return scores


def _table(title, scores):
    lines = [f"{title}", "", "| detector | found | first face right | other boxes | ms per image (median) |",
             "|---|---|---|---|---|"]
    lines += [s.row() for s in scores.values()]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rigsense.eval_face_detection",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--data", default=os.environ.get("RIGSENSE_DATA", "../shared/data"),
                        help="the shared data folder (default $RIGSENSE_DATA, else ../shared/data)")
    parser.add_argument("--subjects", default="1-66", help="FG-NET subjects first-last (default 1-66)")
    parser.add_argument("--detectors", default="alt2,checked,blazeface_short,blazeface_full",
                        help="comma-separated: alt2, checked, blazeface_short[_tiles], blazeface_full[_tiles]")
    args = parser.parse_args(argv)
    import cv2

    cv2.setNumThreads(1)
    data = Path(args.data)
    runs = detectors(args.detectors.split(","))
    first, last = (int(v) for v in args.subjects.split("-"))
    fgnet = data / "landmarks" / "fgnet"
    if (fgnet / "eyes.csv").is_file():
        print(_table(f"FG-NET subjects {first:03d}-{last:03d} (truth: the box holds both true pupils)",
                     evaluate_fgnet(fgnet, runs, first, last)))
        print()
    else:
        print(f"FG-NET: {fgnet} absent, skipped", file=sys.stderr)
    people = data / "people"
    if people.is_dir():
        print(_table("People (truth: the box holds the annotated head point, at most 3 head segments wide)",
                     evaluate_people(people, runs)))
    else:
        print(f"people: {people} absent, skipped", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
