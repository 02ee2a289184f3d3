#!/usr/bin/python3
"""Rebuilds a float TFLite graph (MediaPipe's BlazePose landmark, pose detection and BlazeFace face detection networks) as ONNX
that OpenCV dnn 4.6 loads.

    tflite_to_onnx.py in.tflite out.onnx [--outputs NAME ...]

Activations are NHWC in TFLite and NCHW here: 4-D weights are transposed (CONV_2D OHWI -> OIHW,
DEPTHWISE_CONV_2D 1HW(C*m) -> (C*m)1HW with group C), paddings and concatenation axes are moved,
and a RESHAPE of a 4-D tensor is preceded by a transpose back to NHWC so the flattened order is
TFLite's. SAME padding becomes explicit (TFLite puts the odd pixel at the end). The network input
becomes "input", NCHW (1, 3, H, W), what cv::dnn::blobFromImage gives. Only the operators that
reach the requested outputs are kept (so the landmark network's segmentation decoder is dropped).

Written for OpenCV 4.6's importer: Clip carries min/max as attributes (the opset-6 form; 4.6 does
not read them as inputs), Resize has its roi input (empty) then scales. float16 weights
(DEQUANTIZE) and pruned CSR weights (DENSIFY) become float32 initialisers.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from tflite_reader import Graph, read_tflite  # noqa: E402

NHWC_TO_NCHW_AXIS = {0: 0, 1: 2, 2: 3, 3: 1}


def same_pads(size: int, kernel: int, stride: int, dilation: int = 1) -> tuple[int, int]:
    """TFLite SAME padding of one spatial dimension: (begin, end), the odd pixel at the end."""
    out = math.ceil(size / stride)
    total = max((out - 1) * stride + (kernel - 1) * dilation + 1 - size, 0)
    return total // 2, total - total // 2


class Converter:
    def __init__(self, graph: Graph):
        self.g = graph
        self.nodes: list = []
        self.inits: list = []
        self.consts: dict[int, np.ndarray] = {}
        self.counter = 0
        for i, t in enumerate(graph.tensors):
            if t.data is not None:
                self.consts[i] = t.data

    def name(self, index: int) -> str:
        return f"t{index}"

    def fresh(self, stem: str) -> str:
        self.counter += 1
        return f"{stem}_{self.counter}"

    def init(self, array: np.ndarray, stem: str) -> str:
        n = self.fresh(stem)
        self.inits.append(numpy_helper.from_array(array, n))
        return n

    def activation(self, out: str, kind: str | None) -> None:
        """Appends the fused activation writing `out` from out + '_pre'."""
        if kind is None:
            return
        if kind == "RELU":
            self.nodes.append(helper.make_node("Relu", [out + "_pre"], [out]))
        elif kind == "RELU6":
            self.nodes.append(helper.make_node("Clip", [out + "_pre"], [out], min=0.0, max=6.0))
        elif kind == "RELU_N1_TO_1":
            self.nodes.append(helper.make_node("Clip", [out + "_pre"], [out], min=-1.0, max=1.0))
        else:
            raise ValueError(f"fused activation {kind} is not supported")

    def needed(self, outputs: list[int]) -> list[int]:
        """Indices of the operators the outputs depend on, in graph order."""
        producer = {o: k for k, op in enumerate(self.g.operators) for o in op.outputs}
        keep, stack = set(), list(outputs)
        while stack:
            t = stack.pop()
            k = producer.get(t)
            if k is None or k in keep:
                continue
            keep.add(k)
            stack.extend(i for i in self.g.operators[k].inputs if i >= 0)
        return sorted(keep)

    def convert(self, output_names: list[str] | None) -> onnx.ModelProto:
        g = self.g
        outputs = list(g.outputs)
        if output_names:
            by_name = {g.tensors[i].name: i for i in g.outputs}
            missing = [n for n in output_names if n not in by_name]
            if missing:
                raise ValueError(f"outputs {missing} not in the graph's outputs {sorted(by_name)}")
            outputs = [by_name[n] for n in output_names]
        for k in self.needed(outputs):
            self.op(g.operators[k])
        (inp,) = g.inputs
        shape = g.tensors[inp].shape
        graph_inputs = [helper.make_tensor_value_info("input", TensorProto.FLOAT, [shape[0], shape[3], shape[1], shape[2]])]
        self.nodes.insert(0, helper.make_node("Identity", ["input"], [self.name(inp)]))
        graph_outputs = []
        for o in outputs:
            t = g.tensors[o]
            if len(t.shape) == 4:  # back to TFLite's NHWC
                self.nodes.append(helper.make_node("Transpose", [self.name(o)], [t.name], perm=[0, 2, 3, 1]))
            else:
                self.nodes.append(helper.make_node("Identity", [self.name(o)], [t.name]))
            graph_outputs.append(helper.make_tensor_value_info(t.name, TensorProto.FLOAT, list(t.shape)))
        graph = helper.make_graph(self.nodes, "converted_from_tflite", graph_inputs, graph_outputs, self.inits)
        model = helper.make_model(graph, producer_name="rigsense scripts/pose_model/tflite_to_onnx.py",
                                  opset_imports=[helper.make_opsetid("", 11)])
        model.ir_version = 6
        return model

    def op(self, op) -> None:
        g, t = self.g, self.g.tensors
        ins, (out,) = op.inputs, op.outputs
        o = op.options
        if op.op in ("DEQUANTIZE", "DENSIFY"):
            if ins[0] not in self.consts:
                raise ValueError(f"{op.op} of a non-constant tensor {t[ins[0]].name}")
            self.consts[out] = self.consts[ins[0]].astype(np.float32)
            return
        name = self.name(out)
        act = o.get("activation")
        target = name + "_pre" if act else name
        if op.op in ("CONV_2D", "DEPTHWISE_CONV_2D"):
            x, w, b = ins[0], self.consts[ins[1]].astype(np.float32), ins[2] if len(ins) > 2 else -1
            in_shape = t[x].shape
            if op.op == "CONV_2D":
                weight = w.transpose(0, 3, 1, 2)  # OHWI -> OIHW
                group = 1
            else:
                weight = w.transpose(3, 0, 1, 2)  # 1 H W (C m) -> (C m) 1 H W
                group = in_shape[3]
            kh, kw = weight.shape[2], weight.shape[3]
            dh, dw = o.get("dilation_h", 1), o.get("dilation_w", 1)
            if o["padding"] == 0:
                ph, pw = same_pads(in_shape[1], kh, o["stride_h"], dh), same_pads(in_shape[2], kw, o["stride_w"], dw)
            else:
                ph, pw = (0, 0), (0, 0)
            inputs = [self.name(x), self.init(weight, "w")]
            if b >= 0:
                inputs.append(self.init(self.consts[b].astype(np.float32), "b"))
            self.nodes.append(helper.make_node("Conv", inputs, [target], kernel_shape=[kh, kw],
                                               strides=[o["stride_h"], o["stride_w"]], dilations=[dh, dw],
                                               pads=[ph[0], pw[0], ph[1], pw[1]], group=group))
        elif op.op == "MAX_POOL_2D":
            in_shape = t[ins[0]].shape
            kh, kw, sh, sw = o["filter_h"], o["filter_w"], o["stride_h"], o["stride_w"]
            ph, pw = (same_pads(in_shape[1], kh, sh), same_pads(in_shape[2], kw, sw)) if o["padding"] == 0 else ((0, 0), (0, 0))
            self.nodes.append(helper.make_node("MaxPool", [self.name(ins[0])], [target], kernel_shape=[kh, kw],
                                               strides=[sh, sw], pads=[ph[0], pw[0], ph[1], pw[1]]))
        elif op.op == "ADD":
            operands = []
            for i in ins:
                if i in self.consts:
                    c = self.consts[i].astype(np.float32)
                    operands.append(self.init(c.transpose(0, 3, 1, 2) if c.ndim == 4 else c, "c"))
                else:
                    operands.append(self.name(i))
            self.nodes.append(helper.make_node("Add", operands, [target]))
        elif op.op == "PAD":
            p = self.consts[ins[1]].astype(np.int64)  # (4, 2) NHWC
            if len(t[ins[0]].shape) != 4:
                raise ValueError("PAD of a tensor that is not 4-D")
            order = [0, 3, 1, 2]
            pads = np.array([p[a, 0] for a in order] + [p[a, 1] for a in order], np.int64)
            self.nodes.append(helper.make_node("Pad", [self.name(ins[0]), self.init(pads, "pads")], [target],
                                               mode="constant"))
        elif op.op == "RESIZE_BILINEAR":
            in_shape, out_shape = t[ins[0]].shape, t[out].shape
            scales = np.array([1, 1, out_shape[1] / in_shape[1], out_shape[2] / in_shape[2]], np.float32)
            mode = ("align_corners" if o.get("align_corners") else
                    "half_pixel" if o.get("half_pixel_centers") else "asymmetric")
            roi = self.init(np.zeros(0, np.float32), "roi")
            self.nodes.append(helper.make_node("Resize", [self.name(ins[0]), roi, self.init(scales, "scales")],
                                               [target], mode="linear", coordinate_transformation_mode=mode))
        elif op.op == "DEPTH_TO_SPACE":
            self.nodes.append(helper.make_node("DepthToSpace", [self.name(ins[0])], [target],
                                               blocksize=o["block_size"], mode="DCR"))
        elif op.op == "RESHAPE":
            src = self.name(ins[0])
            if len(t[ins[0]].shape) == 4:
                nhwc = self.fresh("nhwc")
                self.nodes.append(helper.make_node("Transpose", [src], [nhwc], perm=[0, 2, 3, 1]))
                src = nhwc
            if len(t[out].shape) == 4:
                raise ValueError("RESHAPE to a 4-D tensor is not supported")
            shape = np.array(t[out].shape, np.int64)
            self.nodes.append(helper.make_node("Reshape", [src, self.init(shape, "shape")], [target]))
        elif op.op == "CONCATENATION":
            rank = len(t[out].shape)
            axis = o["axis"] % rank
            if rank == 4:
                axis = NHWC_TO_NCHW_AXIS[axis]
            self.nodes.append(helper.make_node("Concat", [self.name(i) for i in ins], [target], axis=axis))
        elif op.op == "LOGISTIC":
            self.nodes.append(helper.make_node("Sigmoid", [self.name(ins[0])], [target]))
        elif op.op == "RELU":  # a standalone RELU (BlazeFace's after each residual ADD)
            self.nodes.append(helper.make_node("Relu", [self.name(ins[0])], [target]))
        else:
            raise ValueError(f"operator {op.op} is not supported by this converter")
        self.activation(name, act)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("tflite")
    parser.add_argument("onnx")
    parser.add_argument("--outputs", nargs="*", help="output tensor names to keep (default: all)")
    args = parser.parse_args()
    model = Converter(read_tflite(args.tflite)).convert(args.outputs)
    tmp = args.onnx + ".tmp"
    onnx.save(model, tmp)
    os.replace(tmp, args.onnx)
    print(f"{args.tflite} -> {args.onnx}: {len(model.graph.node)} nodes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
