"""Scoring of waving detectors per segment and per action (scripts/eval-waving, docs/body.md).

A segment is a labelled stretch of frames (a generated gesture's frames, or a UTKinect action);
a detector marks frames, and the segment counts as "waving" when at least half of its frames are
marked (the rule of scripts/eval-body). Precision, recall and F1 are over segments, positives
being the wave actions.
"""
from __future__ import annotations

import csv
from collections import defaultdict
from pathlib import Path

import numpy as np

from . import body

__all__ = [
    "NAIVE", "Score", "UTKinect", "detector", "naive_hand_above_shoulder", "score_generated",
]


UTKINECT_WAVE = "waveHands"


def naive_hand_above_shoulder(joints: np.ndarray, joint_set: str = "kinect_v1") -> np.ndarray:
    """The baseline the issue quotes: a frame is waving when either hand is above its shoulder (y up)."""
    names = list(body.joint_names(joint_set))
    j = {n: names.index(n) for n in ("HandLeft", "ShoulderLeft", "HandRight", "ShoulderRight")}
    with np.errstate(invalid="ignore"):
        left = joints[:, j["HandLeft"], 1] > joints[:, j["ShoulderLeft"], 1]
        right = joints[:, j["HandRight"], 1] > joints[:, j["ShoulderRight"], 1]
    return left | right


def detector(options: body.WaveOptions):
    """A frame marker from the library's detector with `options` (timestamps as given)."""
    return lambda joints, times: np.asarray(body._body.detect_waving(joints, times, "kinect_v1", options)["waving"])


NAIVE = lambda joints, times: naive_hand_above_shoulder(joints)  # noqa: E731


class Score:
    """Counts per action of segments marked waving; precision / recall / F1 over segments."""

    def __init__(self):
        self.marked = defaultdict(int)
        self.total = defaultdict(int)
        self.positive = {}

    def add(self, action: str, positive: bool, waving_share: float):
        self.marked[action] += waving_share >= 0.5
        self.total[action] += 1
        self.positive[action] = positive

    def counts(self):
        tp = sum(m for a, m in self.marked.items() if self.positive[a])
        fn = sum(self.total[a] - m for a, m in self.marked.items() if self.positive[a])
        fp = sum(m for a, m in self.marked.items() if not self.positive[a])
        return tp, fp, fn

    def prf(self):
        tp, fp, fn = self.counts()
        p, r = tp / max(1, tp + fp), tp / max(1, tp + fn)
        return p, r, 2 * p * r / max(1e-12, p + r)


def score_generated(sequences, mark) -> Score:
    """Scores `mark(joints, timestamps_s) -> (T,) bool` on gestures.make_dataset() sequences."""
    score = Score()
    for seq in sequences:
        waving = mark(seq["joints"], seq["timestamps_s"])
        score.add(seq["action"], seq["positive"], float(np.mean(waving[seq["gesture"]])))
    return score


class UTKinect:
    """UTKinect-Action3D episodes (contract clock: row / 15 fps, as scripts/eval-body)."""

    def __init__(self, root: Path):
        self.segments = list(csv.DictReader(open(root / "segments.csv")))
        self.sequences = {}
        for s in range(1, 11):
            for e in (1, 2):
                path = root / "joints" / f"joints_s{s:02d}_e{e:02d}.txt"
                self.sequences[(s, e)] = body.load_utkinect(str(path))

    def score(self, subjects, mark) -> Score:
        score = Score()
        for (subject, episode), seq in self.sequences.items():
            if subject not in subjects:
                continue
            times = np.arange(len(seq["joints"]), dtype=np.float64) / 15.0
            waving = mark(seq["joints"], times)
            for s in self.segments:
                if (int(s["subject"]), int(s["episode"])) != (subject, episode) or s["start_frame"] == "NaN":
                    continue
                f = seq["frame_numbers"]
                inside = (f >= float(s["start_frame"])) & (f <= float(s["end_frame"]))
                if inside.any():
                    score.add(s["action"], s["action"] == UTKINECT_WAVE, float(np.mean(waving[inside])))
        return score
