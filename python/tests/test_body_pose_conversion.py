"""The ONNX rebuilt from MediaPipe's TFLite pose and face detection networks (scripts/fetch-pose-model) against an
independent oracle: a numpy interpreter of the TFLite graph itself (NHWC, each operator's TFLite
semantics written out below), both run on the same real photographs.

The flatbuffer is read with scripts/pose_model/tflite_reader.py (a parser, no arithmetic); the
arithmetic of every operator here is TFLite's, not the converter's (no weight transposes, no
NCHW, SAME padding computed from TFLite's rule, half-pixel bilinear resize written out).
"""
import math
import os
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from conftest import ROOT, data_path

sys.path.insert(0, str(ROOT / "scripts" / "pose_model"))
MODELS = Path(os.environ.get("RIGSENSE_POSE_MODEL_DIR", ROOT / "models" / "pose"))
FACE_MODELS = Path(os.environ.get("RIGSENSE_FACE_DETECTION_MODEL_DIR", ROOT / "models" / "face_detection"))
NPM = ROOT / ".models" / "node_modules" / "@mediapipe"


def require(path: Path) -> Path:
    if not path.exists():
        pytest.skip(f"pose model not fetched: {path} absent (run scripts/fetch-pose-model)")
    return path


def _same(size, k, s, d=1):
    out = math.ceil(size / s)
    total = max((out - 1) * s + (k - 1) * d + 1 - size, 0)
    return total // 2, total - total // 2


def _act(x, kind):
    if kind is None:
        return x
    if kind == "RELU":
        return np.maximum(x, 0)
    if kind == "RELU6":
        return np.clip(x, 0, 6)
    raise NotImplementedError(kind)


def _windows(x, kh, kw, sh, sw, padding, fill=0.0):
    """(1, Ho, Wo, C, kh, kw) windows of an NHWC tensor under TFLite's padding rule."""
    if padding == 0:  # SAME
        (t, b), (l, r) = _same(x.shape[1], kh, sh), _same(x.shape[2], kw, sw)
        x = np.pad(x, ((0, 0), (t, b), (l, r), (0, 0)), constant_values=fill)
    v = np.lib.stride_tricks.sliding_window_view(x, (kh, kw), axis=(1, 2))
    return v[:, ::sh, ::sw]


def run_tflite(graph, image_nhwc, wanted):
    """Interprets the graph's operators in order on float64 NHWC tensors."""
    val = {i: t.data.astype(np.float64) for i, t in enumerate(graph.tensors) if t.data is not None}
    (inp,) = graph.inputs
    val[inp] = image_nhwc.astype(np.float64)
    for op in graph.operators:
        o, ins, out = op.options, op.inputs, op.outputs[0]
        if op.op in ("DEQUANTIZE", "DENSIFY"):
            val[out] = val[ins[0]]
        elif op.op == "CONV_2D":
            w = val[ins[1]]  # O H W I
            win = _windows(val[ins[0]], w.shape[1], w.shape[2], o["stride_h"], o["stride_w"], o["padding"])
            y = np.einsum("nhwcij,oijc->nhwo", win, w, optimize=True) + val[ins[2]]
            val[out] = _act(y, o["activation"])
        elif op.op == "DEPTHWISE_CONV_2D":
            w = val[ins[1]]  # 1 H W C (depth multiplier 1 in these networks)
            win = _windows(val[ins[0]], w.shape[1], w.shape[2], o["stride_h"], o["stride_w"], o["padding"])
            y = np.einsum("nhwcij,ijc->nhwc", win, w[0], optimize=True) + val[ins[2]]
            val[out] = _act(y, o["activation"])
        elif op.op == "MAX_POOL_2D":
            win = _windows(val[ins[0]], o["filter_h"], o["filter_w"], o["stride_h"], o["stride_w"], o["padding"],
                           fill=-np.inf)
            val[out] = _act(win.max(axis=(4, 5)), o["activation"])
        elif op.op == "ADD":
            val[out] = _act(val[ins[0]] + val[ins[1]], o["activation"])
        elif op.op == "PAD":
            val[out] = np.pad(val[ins[0]], val[ins[1]].astype(int))
        elif op.op == "RESIZE_BILINEAR":
            x = val[ins[0]]
            oh, ow = (int(v) for v in val[ins[1]])
            assert o["half_pixel_centers"] and not o["align_corners"]

            def axis(n_in, n_out):
                src = (np.arange(n_out) + 0.5) * n_in / n_out - 0.5
                lo = np.floor(src)
                frac = src - lo
                lo = lo.astype(int)
                return np.clip(lo, 0, n_in - 1), np.clip(lo + 1, 0, n_in - 1), frac

            y0, y1, fy = axis(x.shape[1], oh)
            x0, x1, fx = axis(x.shape[2], ow)
            top = x[:, y0][:, :, x0] * (1 - fx)[None, None, :, None] + x[:, y0][:, :, x1] * fx[None, None, :, None]
            bot = x[:, y1][:, :, x0] * (1 - fx)[None, None, :, None] + x[:, y1][:, :, x1] * fx[None, None, :, None]
            val[out] = top * (1 - fy)[None, :, None, None] + bot * fy[None, :, None, None]
        elif op.op == "DEPTH_TO_SPACE":
            x, b = val[ins[0]], o["block_size"]
            n, h, w, c = x.shape
            y = x.reshape(n, h, w, b, b, c // (b * b)).transpose(0, 1, 3, 2, 4, 5)
            val[out] = y.reshape(n, h * b, w * b, c // (b * b))
        elif op.op == "RESHAPE":
            val[out] = val[ins[0]].reshape(graph.tensors[out].shape)
        elif op.op == "CONCATENATION":
            val[out] = np.concatenate([val[i] for i in ins], axis=o["axis"])
        elif op.op == "LOGISTIC":
            val[out] = 1 / (1 + np.exp(-val[ins[0]]))
        elif op.op == "RELU":
            val[out] = np.maximum(val[ins[0]], 0)
        else:
            raise NotImplementedError(op.op)
    by_name = {graph.tensors[i].name: i for i in graph.outputs}
    return [val[by_name[n]] for n in wanted]


def crops(size, count):
    """`count` square crops of real photographs of people, RGB float in [0, 1], `size` pixels."""
    out = []
    for name in ["coco/000000196141.jpg", "mpii/004645041.jpg", "h36m/S1"][:count]:
        path = data_path("people/" + name)
        if path.is_dir():
            path = sorted(path.rglob("*.jpg"))[0]
        bgr = cv2.imread(str(path))
        h, w = bgr.shape[:2]
        s = min(h, w)
        sq = bgr[(h - s) // 2:(h - s) // 2 + s, (w - s) // 2:(w - s) // 2 + s]
        out.append(cv2.resize(sq, (size, size), interpolation=cv2.INTER_AREA)[:, :, ::-1].astype(np.float32) / 255)
    return out


@pytest.mark.parametrize("tflite,onnx_path,size,outputs,scale", [
    ("pose/pose_landmark_lite.tflite", MODELS / "pose_landmark_lite.onnx", 256, ["Identity", "Identity_1"], (0, 1)),
    ("pose/pose_solution_packed_assets.data", MODELS / "pose_detection.onnx", 224, ["Identity", "Identity_1"],
     (-1, 1)),
    ("face_detection/face_detection_short_range.tflite", FACE_MODELS / "face_detection_short_range.onnx", 128,
     ["regressors", "classificators"], (-1, 1)),
    ("face_detection/face_detection_full_range.tflite", FACE_MODELS / "face_detection_full_range.onnx", 192,
     ["reshaped_regressor_face_4", "reshaped_classifier_face_4"], (-1, 1)),
], ids=lambda v: v.name if isinstance(v, Path) else None)
def test_onnx_matches_numpy_interpreter_of_tflite(tflite, onnx_path, size, outputs, scale):
    from tflite_reader import read_tflite
    graph = read_tflite(str(require(NPM / tflite)))
    onnx_name = onnx_path.name
    net = cv2.dnn.readNetFromONNX(str(require(onnx_path)))
    lo, hi = scale
    for rgb in crops(size, 2):
        x = rgb * (hi - lo) + lo
        expected = run_tflite(graph, x[None], outputs)
        net.setInput(np.ascontiguousarray(x.transpose(2, 0, 1)[None]), "input")
        got = net.forward(outputs)
        for name, e, g in zip(outputs, expected, got):
            assert g.shape == e.shape, name
            err = np.abs(g - e).max()
            # float32 OpenCV against the float64 interpreter: relative to the output's range (measured: 3e-6 of it at most)
            assert err <= 2e-5 * max(1.0, np.abs(e).max()), f"{onnx_name} {name}: max |diff| {err}"
