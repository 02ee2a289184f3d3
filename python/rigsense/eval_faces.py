"""Evaluate the LBP recognisers on a labelled image folder: accuracy and confusion matrix under
image-level stratified k-fold or leave-one-subject-out (issue 7; docs/face-lbp.md).

Layouts:
  class folders  DIR/<label>/<image>       (AT&T/ORL: DIR/s1/1.pgm; subject = label)
  yale           DIR/subjectNN.<label>     (Yale A; GIF without extension, read with PIL since
                                            OpenCV 4.6's imread does not read GIF)

Command line::

    /usr/bin/python3 -m rigsense.eval_faces --dataset att  --data ../shared/data
    /usr/bin/python3 -m rigsense.eval_faces --dataset yale --protocol loso --data ../shared/data
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from . import _face_lbp

__all__ = [
    "confusion", "descriptor_matrix", "evaluate", "folds_for", "lbph_accuracy",
    "load_class_folders", "load_yale", "nested_loso", "print_report", "read_grey",
    "search_candidates",
]



def read_grey(path):
    """A grey uint8 image; GIF (Yale) through PIL, everything else through OpenCV."""
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if image is None:
        from PIL import Image

        with Image.open(path) as pil:
            image = np.asarray(pil.convert("L"), dtype=np.uint8).copy()
    return image


def load_class_folders(root):
    """Images of DIR/<label>/*, label names sorted naturally; returns images, labels, subjects, names."""
    root = Path(root)
    folders = sorted((d for d in root.iterdir() if d.is_dir()), key=lambda d: (len(d.name), d.name))
    images, labels = [], []
    for index, folder in enumerate(folders):
        for path in sorted(folder.iterdir(), key=lambda p: (len(p.name), p.name)):
            if path.is_file() and not path.name.startswith("README"):
                images.append(read_grey(path))
                labels.append(index)
    return images, np.array(labels), np.array(labels), [f.name for f in folders]


def load_yale(root, label_names=("normal", "happy", "sad"), drop=("subject04.sad",)):
    """Yale A images subjectNN.<label> for the given labels; drops the database's known defect
    (subject04.sad is a copy of subject04.normal)."""
    root = Path(root)
    images, labels, subjects = [], [], []
    for path in sorted(root.iterdir()):
        subject, _, label = path.name.partition(".")
        if label not in label_names or path.name in drop or not subject.startswith("subject"):
            continue
        images.append(read_grey(path))
        labels.append(label_names.index(label))
        subjects.append(int(subject[len("subject"):]))
    return images, np.array(labels), np.array(subjects), list(label_names)


def folds_for(protocol, labels, subjects, k, seed):
    if protocol == "kfold":
        return np.asarray(_face_lbp.stratified_folds(labels, k, seed))
    if protocol == "loso":
        _, folds = np.unique(subjects, return_inverse=True)
        return folds
    raise ValueError(f"protocol: must be 'kfold' or 'loso', got {protocol!r}")


def confusion(truth, predicted, n_classes):
    matrix = np.zeros((n_classes, n_classes), int)
    for t, p in zip(truth, predicted):
        matrix[t, p] += 1
    return matrix


def descriptor_matrix(images, **recognizer_options):
    """(X, has_face): one descriptor row per image of a FaceRecognizer built with
    `recognizer_options`, zeros where no face was found, and which rows hold a face."""
    recognizer = _face_lbp.FaceRecognizer(**recognizer_options)
    descriptors = [recognizer.descriptor(image) for image in images]
    length = next(len(d) for d in descriptors if d is not None)
    X = np.stack([d if d is not None else np.zeros(length, np.float32) for d in descriptors])
    return X, np.array([d is not None for d in descriptors])


def evaluate(images, labels, folds, **recognizer_options):
    """Cross-validated predictions of a FaceRecognizer built with `recognizer_options`.

    Images without a detected face count as errors (predicted -1). Returns dict(accuracy,
    predicted, no_face).
    """
    X, has_face = descriptor_matrix(images, **recognizer_options)
    no_face = [int(i) for i in np.flatnonzero(~has_face)]
    predicted = np.full(len(labels), -1)
    for fold in np.unique(folds):
        train = (folds != fold) & has_face
        test = (folds == fold) & has_face
        if not test.any():
            continue
        model = _face_lbp.FaceRecognizer(**recognizer_options)
        model.fit_descriptors(X[train], labels[train])
        predicted[test] = model.predict_descriptors(X[test])
    return {"accuracy": float(np.mean(predicted == labels)), "predicted": predicted, "no_face": no_face}


# Protocol nested-loso: the settings the expression preset was chosen among (docs/face-lbp.md,
# "Caveat"), searched again inside every outer fold. The first candidate is the report's R = 1.
NESTED_SEARCH = {"radius": (1.0, 2.0), "C": (1.0, 10.0, 100.0), "grid": ((6, 6), (7, 7), (8, 8))}


def search_candidates(search):
    """Every combination of the searched settings, as recogniser-option overrides, in order."""
    candidates = [{}]
    for key, values in search.items():
        candidates = [dict(c, **{key: v}) for c in candidates for v in values]
    return candidates


def nested_loso(images, labels, subjects, search=None, **recognizer_options):
    """Leave-one-subject-out with the settings chosen inside each fold: for every held-out subject,
    each candidate of `search` (default NESTED_SEARCH) is scored by leave-one-subject-out over the
    other subjects alone, the best (ties: the earlier candidate) is trained on all of them and
    predicts the held-out subject. An unbiased estimate of the whole procedure, selection
    included, which plain LOSO of a setting chosen on the same images is not. Returns evaluate()'s
    dict plus "chosen": the candidate chosen for each outer fold."""
    candidates = search_candidates(NESTED_SEARCH if search is None else search)
    _, folds = np.unique(subjects, return_inverse=True)
    descriptors = {}  # descriptor settings -> (X, has_face), computed once: C does not change them

    def descriptors_for(options):
        key = tuple(sorted((k, v) for k, v in options.items() if k != "C"))
        if key not in descriptors:
            descriptors[key] = descriptor_matrix(images, **options)
        return descriptors[key]

    def predict(options, train, test):
        X, has_face = descriptors_for(options)
        out = np.full(int(np.sum(test)), -1)
        train, usable = train & has_face, has_face[test]
        model = _face_lbp.FaceRecognizer(**options)
        model.fit_descriptors(X[train], labels[train])
        if usable.any():
            out[usable] = model.predict_descriptors(X[test & has_face])
        return out

    predicted = np.full(len(labels), -1)
    chosen = []
    for fold in np.unique(folds):
        outer_train, outer_test = folds != fold, folds == fold
        best, best_hits = None, -1
        for candidate in candidates:
            options = dict(recognizer_options, **candidate)
            hits = sum(int(np.sum(predict(options, outer_train & (folds != inner), folds == inner)
                                  == labels[folds == inner]))
                       for inner in np.unique(folds[outer_train]))
            if hits > best_hits:
                best, best_hits = candidate, hits
        chosen.append(best)
        predicted[outer_test] = predict(dict(recognizer_options, **best), outer_train, outer_test)
    no_face = [int(i) for i in np.flatnonzero(~descriptors_for(dict(recognizer_options, **candidates[0]))[1])]
    return {"accuracy": float(np.mean(predicted == labels)), "predicted": predicted, "no_face": no_face,
            "chosen": chosen}


def lbph_accuracy(images, labels, folds, size=None):
    """OpenCV's LBPH recogniser (radius 1, 8 neighbours, 8x8 cells) under the same folds."""
    import cv2

    predicted = np.full(len(labels), -1)
    prepared = [cv2.resize(i, size, interpolation=cv2.INTER_AREA) if size else i for i in images]
    for fold in np.unique(folds):
        train = np.flatnonzero(folds != fold)
        model = cv2.face.LBPHFaceRecognizer_create(1, 8, 8, 8)
        model.train([prepared[i] for i in train], labels[train].astype(np.int32))
        for i in np.flatnonzero(folds == fold):
            predicted[i] = model.predict(prepared[i])[0]
    return float(np.mean(predicted == labels))


def print_report(title, result, labels, names, out=sys.stdout):
    n = len(names)
    valid = result["predicted"] >= 0
    matrix = confusion(labels[valid], result["predicted"][valid], n)
    print(f"{title}: accuracy {100 * result['accuracy']:.2f} % ({int(np.sum(result['predicted'] == labels))}/"
          f"{len(labels)}), no face in {len(result['no_face'])}", file=out)
    if n <= 12:
        width = max(8, max(len(s) for s in names) + 1)
        print(" " * width + "".join(f"{s:>{width}}" for s in names) + "   (rows: truth, columns: predicted)", file=out)
        for i, name in enumerate(names):
            print(f"{name:>{width}}" + "".join(f"{v:>{width}d}" for v in matrix[i]), file=out)
    else:
        errors = [(names[t], names[p]) for t, p in zip(labels, result["predicted"]) if t != p]
        print(f"  {len(errors)} errors (truth -> predicted): "
              + ", ".join(f"{t}->{p if p != -1 else 'none'}" for t, p in errors[:20]), file=out)


DATASETS = {
    # dataset: (relative path, loader, recogniser options, default protocol)
    "att": ("faces/att_faces", load_class_folders,
            dict(task="identity", input="cropped", keep_size=True), "kfold"),
    "yale": ("expressions/yalefaces", load_yale, dict(task="expression", input="detect"), "loso"),
}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m rigsense.eval_faces", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dataset", choices=sorted(DATASETS), help="a known data set under --data")
    parser.add_argument("--folder", help="a class-folder layout DIR/<label>/<image> instead of --dataset")
    parser.add_argument("--data", default=os.environ.get("RIGSENSE_DATA", str(Path.cwd().parent / "shared" / "data")))
    parser.add_argument("--protocol", choices=["kfold", "loso", "both", "nested-loso"],
                        help="nested-loso: LOSO with radius, C and grid chosen by an inner LOSO in every fold")
    parser.add_argument("--folds", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--classifier", choices=["svm", "knn"], default="svm")
    parser.add_argument("--kernel", choices=["linear", "rbf", "chi2"])
    parser.add_argument("--C", type=float)
    parser.add_argument("--method", choices=["basic", "u2", "riu2", "default"])
    parser.add_argument("--radius", type=float)
    parser.add_argument("--grid", type=int, nargs=2)
    parser.add_argument("--alignment", choices=["eyes", "box"])
    parser.add_argument("--lbph", action="store_true", help="also run OpenCV's LBPH recogniser (image-level folds)")
    args = parser.parse_args(argv)

    if args.folder:
        images, labels, subjects, names = load_class_folders(args.folder)
        options, default_protocol = dict(task="identity", input="detect"), "kfold"
    elif args.dataset:
        relative, loader, options, default_protocol = DATASETS[args.dataset]
        root = Path(args.data) / relative
        if not root.exists():
            print(f"data absent: {root} (set --data or RIGSENSE_DATA)", file=sys.stderr)
            return 2
        images, labels, subjects, names = loader(root)
        options = dict(options)
    else:
        parser.error("give --dataset or --folder")
    options["classifier"] = args.classifier
    for key in ("kernel", "C", "method", "radius", "alignment"):
        if getattr(args, key) is not None:
            options[key] = getattr(args, key)
    if args.grid:
        options["grid"] = tuple(args.grid)
    print(f"{len(images)} images, {len(names)} classes, options {options}")
    protocols = ["kfold", "loso"] if args.protocol == "both" else [args.protocol or default_protocol]
    if protocols == ["nested-loso"]:
        started = time.perf_counter()
        result = nested_loso(images, labels, subjects, **options)
        print_report(f"nested-loso ({len(np.unique(subjects))} folds, {len(search_candidates(NESTED_SEARCH))} "
                     f"candidates searched in each)", result, labels, names)
        counts = {}
        for candidate in result["chosen"]:
            text = ", ".join(f"{k} {v}" for k, v in candidate.items())
            counts[text] = counts.get(text, 0) + 1
        print("  chosen per fold: " + "; ".join(f"{t} ({n}x)" for t, n in sorted(counts.items(), key=lambda x: -x[1])))
        print(f"  ({time.perf_counter() - started:.1f} s)")
        return 0
    for protocol in protocols:
        folds = folds_for(protocol, labels, subjects, args.folds, args.seed)
        started = time.perf_counter()
        result = evaluate(images, labels, folds, **options)
        title = f"{protocol} ({len(np.unique(folds))} folds)"
        print_report(title, result, labels, names)
        print(f"  ({time.perf_counter() - started:.1f} s)")
        if args.lbph and protocol == "kfold":
            print(f"  OpenCV LBPH under the same folds: {100 * lbph_accuracy(images, labels, folds):.2f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
