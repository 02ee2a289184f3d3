"""PCKh@0.5 of rigsense.body.PoseEstimator on ../shared/data/people (docs/body-pose.md).

Scored joints: both shoulders, elbows and wrists, and one head point, where annotated (v > 0).
A joint is correct when the prediction lies within 0.5 x the person's head segment. Per data set:

| set | head point (annotation) | head segment | head point (prediction) |
|---|---|---|---|
| COCO | nose | 0.6 x shoulder width | nose |
| MPII, MHP | midpoint of head top and upper neck | head top - upper neck | midpoint of the ears |
| AIC, CrowdPose | midpoint of head top and neck | head top - neck | midpoint of the ears |
| J-HMDB | head | 2 x (head - neck) | midpoint of the ears |
| Human3.6M | midpoint of head and neck base | head - thorax | midpoint of the ears |

People are matched one to one to detections, greedily by the most correct joints (ties: the
smaller mean error); a person counts as matched when a detection is assigned and its mean error
over the scored joints is below one head segment. People with no scored joint annotated (COCO's
crowd members with 0 keypoints) are listed and left out.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

__all__ = [
    "Image", "ImageResult", "Person", "evaluate_image", "load", "per_joint_table",
    "predicted_joints", "table",
]


UPPER = ["left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist"]
SCORED = UPPER + ["head"]


@dataclasses.dataclass
class Person:
    joints: dict  # name -> (x, y), scored joints that are annotated
    head_size: float
    box: tuple = None  # (x, y, w, h): the annotation's bbox, else the bounds of all its joints


@dataclasses.dataclass
class Image:
    dataset: str
    path: Path
    people: list
    unscored: int  # annotated people with nothing to score


def _kp(values, n):
    a = np.asarray(values, float).reshape(n, 3)
    return {i: a[i, :2] for i in range(n) if a[i, 2] > 0}


def _mid(a, b):
    return (np.asarray(a) + np.asarray(b)) / 2


def _person(dataset, k):
    """Scored joints and head segment of one annotation (index -> (x, y) of the labelled ones)."""
    j, size = {}, float("nan")
    if dataset == "coco":
        names = dict(zip(UPPER, [5, 6, 7, 8, 9, 10]))
        if 0 in k:
            j["head"] = k[0]
        if 5 in k and 6 in k:
            size = 0.6 * np.linalg.norm(k[5] - k[6])
    elif dataset in ("mpii", "mhp"):
        names = dict(zip(UPPER, [13, 12, 14, 11, 15, 10]))
        if 9 in k and 8 in k:
            j["head"], size = _mid(k[9], k[8]), np.linalg.norm(k[9] - k[8])
    elif dataset == "aic":
        names = dict(zip(UPPER, [3, 0, 4, 1, 5, 2]))
        if 12 in k and 13 in k:
            j["head"], size = _mid(k[12], k[13]), np.linalg.norm(k[12] - k[13])
    elif dataset == "crowdpose":
        names = dict(zip(UPPER, [0, 1, 2, 3, 4, 5]))
        if 12 in k and 13 in k:
            j["head"], size = _mid(k[12], k[13]), np.linalg.norm(k[12] - k[13])
    elif dataset == "jhmdb":
        names = dict(zip(UPPER, [4, 3, 8, 7, 12, 11]))
        if 2 in k and 0 in k:
            j["head"], size = k[2], 2 * np.linalg.norm(k[2] - k[0])
    elif dataset == "h36m":
        names = dict(zip(UPPER, [11, 14, 12, 15, 13, 16]))
        if 10 in k and 9 in k and 8 in k:
            j["head"], size = _mid(k[10], k[9]), np.linalg.norm(k[10] - k[8])
    else:
        raise ValueError(dataset)
    for name, index in names.items():
        if index in k:
            j[name] = k[index]
    return Person(j, float(size))


SETS = {  # folder: (annotation file, keypoints per person)
    "coco": ("test_coco.json", 17), "aic": ("test_aic.json", 14), "crowdpose": ("test_crowdpose.json", 14),
    "mhp": ("test_mhp.json", 16), "jhmdb": ("test_jhmdb_sub1.json", 15), "h36m": ("h36m_coco.json", 17),
}


def load(people_dir: Path) -> list[Image]:
    """Every image of the seven sets with its annotated people."""
    out = []
    for dataset, (file, n) in SETS.items():
        a = json.loads((people_dir / dataset / file).read_text())
        for im in a["images"]:
            path = people_dir / dataset / im["file_name"]
            if dataset == "h36m":
                stem = im["file_name"].split("_")[0]
                path = next((people_dir / "h36m" / stem).rglob(Path(im["file_name"]).name), path)
            anns = [x for x in a["annotations"] if x["image_id"] == im["id"]]
            people = []
            for x in anns:
                p = _person(dataset, _kp(x["keypoints"], n))
                p.box = tuple(x["bbox"])
                people.append(p)
            scored = [p for p in people if p.joints and np.isfinite(p.head_size)]
            out.append(Image(dataset, path, scored, len(people) - len(scored)))
    for x in json.loads((people_dir / "mpii" / "test_mpii.json").read_text()):
        joints = np.asarray(x["joints"], float)
        k = {i: joints[i] for i in range(16) if x["joints_vis"][i] > 0}
        p = _person("mpii", k)
        lo, hi = joints[list(k)].min(0), joints[list(k)].max(0)
        p.box = (lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1])
        out.append(Image("mpii", people_dir / "mpii" / x["image"], [p] if p.joints and np.isfinite(p.head_size) else [],
                         0 if p.joints else 1))
    return out


def predicted_joints(names, keypoints):
    """The scored joints of one detection: name -> (x, y)."""
    idx = {n: i for i, n in enumerate(names)}
    out = {n: keypoints[idx[n], :2] for n in UPPER}
    out["nose"] = keypoints[idx["nose"], :2]
    out["ears"] = _mid(keypoints[idx["left_ear"], :2], keypoints[idx["right_ear"], :2])
    return out


def _score(dataset, person, pred):
    """(correct joints, scored joints, mean error in head segments, per-joint correctness)."""
    hits, errors = {}, []
    for name, truth in person.joints.items():
        guess = pred[name] if name != "head" else pred["nose" if dataset == "coco" else "ears"]
        e = np.linalg.norm(guess - truth) / person.head_size
        errors.append(e)
        hits[name] = bool(e <= 0.5)
    return sum(hits.values()), len(hits), float(np.mean(errors)), hits


@dataclasses.dataclass
class ImageResult:
    dataset: str
    name: str
    people: int
    detections: int
    matched: int
    correct: int
    scored: int
    per_joint: dict  # joint -> [correct, scored]


def evaluate_image(image: Image, detections) -> ImageResult:
    """Matches the image's people to `detections` (each: .names, .keypoints) and scores them."""
    preds = [predicted_joints(d.names, np.asarray(d.keypoints)) for d in detections]
    pairs = []
    for i, p in enumerate(image.people):
        for j, pred in enumerate(preds):
            c, n, err, hits = _score(image.dataset, p, pred)
            pairs.append((-c, err, i, j, n, hits))
    pairs.sort(key=lambda t: (t[0], t[1]))
    used_p, used_d = set(), set()
    per_joint = {n: [0, 0] for n in SCORED}
    correct = matched = 0
    for neg_c, err, i, j, n, hits in pairs:
        if i in used_p or j in used_d:
            continue
        used_p.add(i)
        used_d.add(j)
        correct += -neg_c
        matched += err < 1.0
        for name, ok in hits.items():
            per_joint[name][0] += ok
    scored = 0
    for p in image.people:
        scored += len(p.joints)
        for name in p.joints:
            per_joint[name][1] += 1
    name = image.path.name if image.dataset != "jhmdb" else f"{image.path.parent.name}/{image.path.name}"
    return ImageResult(image.dataset, name, len(image.people), len(detections), matched, correct, scored,
                       per_joint)


def table(results: list[ImageResult]) -> str:
    """The per-image table (markdown) with the totals."""
    lines = ["| set | image | people | detections | matched | PCKh@0.5 |", "|---|---|---|---|---|---|"]
    for r in results:
        pck = f"{100 * r.correct / r.scored:.0f} % ({r.correct}/{r.scored})" if r.scored else "-"
        lines.append(f"| {r.dataset} | {r.name} | {r.people} | {r.detections} | {r.matched} | {pck} |")
    c, s = sum(r.correct for r in results), sum(r.scored for r in results)
    p, m = sum(r.people for r in results), sum(r.matched for r in results)
    lines.append(f"| **all** | {len(results)} images | {p} | {sum(r.detections for r in results)} | {m} | "
                 f"**{100 * c / s:.1f} %** ({c}/{s}) |")
    return "\n".join(lines)


def per_joint_table(results: list[ImageResult]) -> str:
    rows = ["| joint | PCKh@0.5 |", "|---|---|"]
    for n in SCORED:
        c = sum(r.per_joint[n][0] for r in results)
        s = sum(r.per_joint[n][1] for r in results)
        rows.append(f"| {n} | {100 * c / max(s, 1):.0f} % ({c}/{s}) |")
    return "\n".join(rows)
