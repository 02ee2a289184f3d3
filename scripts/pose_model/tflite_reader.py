"""A minimal reader of TFLite flatbuffers: the fields a plain float graph needs, no generated code.

Field slots follow TensorFlow's schema.fbs (../shared/reference/tflite/schema.fbs, the revision
Debian's flatc 2.0.8 compiles): a table's field number i lives at vtable offset 4 + 2 i, and a
union field takes two slots (its type byte, then the table). Read with Debian's python3-flatbuffers.
"""

from __future__ import annotations

import dataclasses

import flatbuffers
import numpy as np
from flatbuffers import number_types as N
from flatbuffers.table import Table

# BuiltinOperator codes (schema.fbs enum BuiltinOperator).
OPS = {0: "ADD", 2: "CONCATENATION", 3: "CONV_2D", 4: "DEPTHWISE_CONV_2D", 5: "DEPTH_TO_SPACE", 6: "DEQUANTIZE",
       14: "LOGISTIC", 17: "MAX_POOL_2D", 19: "RELU", 21: "RELU6", 22: "RESHAPE",
       23: "RESIZE_BILINEAR", 34: "PAD", 54: "PRELU", 124: "DENSIFY"}
# TensorType -> numpy dtype (schema.fbs enum TensorType).
DTYPES = {0: np.float32, 1: np.float16, 2: np.int32, 3: np.uint8, 4: np.int64, 9: np.int8}
# ActivationFunctionType.
ACTIVATIONS = {0: None, 1: "RELU", 2: "RELU_N1_TO_1", 3: "RELU6", 4: "TANH"}


def _off(tab: Table, slot: int) -> int:
    return tab.Offset(4 + 2 * slot)


def _scalar(tab: Table, slot: int, flags, default):
    o = _off(tab, slot)
    return tab.Get(flags, o + tab.Pos) if o else default


def _table(tab: Table, slot: int) -> Table | None:
    o = _off(tab, slot)
    if not o:
        return None
    return Table(tab.Bytes, tab.Indirect(o + tab.Pos))


def _vector_tables(tab: Table, slot: int) -> list[Table]:
    o = _off(tab, slot)
    if not o:
        return []
    start = tab.Vector(o)
    return [Table(tab.Bytes, tab.Indirect(start + 4 * i)) for i in range(tab.VectorLen(o))]


def _vector_np(tab: Table, slot: int, dtype) -> np.ndarray:
    o = _off(tab, slot)
    if not o:
        return np.zeros(0, dtype)
    start = tab.Vector(o)
    n = tab.VectorLen(o)
    return np.frombuffer(tab.Bytes, dtype=dtype, count=n, offset=start).copy()


def _string(tab: Table, slot: int) -> str:
    o = _off(tab, slot)
    return tab.String(o + tab.Pos).decode("utf-8", "replace") if o else ""


@dataclasses.dataclass
class Tensor:
    name: str
    shape: tuple[int, ...]
    dtype: type
    data: np.ndarray | None  # constant contents (reshaped), None for activations


@dataclasses.dataclass
class Operator:
    op: str
    inputs: list[int]
    outputs: list[int]
    options: dict


def _options(op: str, tab: Table | None) -> dict:
    """The builtin options of the ops this reader knows, by schema.fbs field order."""
    if tab is None:
        return {}
    b, i = N.Int8Flags, N.Int32Flags
    if op == "CONV_2D":
        return dict(padding=_scalar(tab, 0, b, 0), stride_w=_scalar(tab, 1, i, 0), stride_h=_scalar(tab, 2, i, 0),
                    activation=ACTIVATIONS[_scalar(tab, 3, b, 0)], dilation_w=_scalar(tab, 4, i, 1),
                    dilation_h=_scalar(tab, 5, i, 1))
    if op == "DEPTHWISE_CONV_2D":
        return dict(padding=_scalar(tab, 0, b, 0), stride_w=_scalar(tab, 1, i, 0), stride_h=_scalar(tab, 2, i, 0),
                    depth_multiplier=_scalar(tab, 3, i, 1), activation=ACTIVATIONS[_scalar(tab, 4, b, 0)],
                    dilation_w=_scalar(tab, 5, i, 1), dilation_h=_scalar(tab, 6, i, 1))
    if op == "MAX_POOL_2D":
        return dict(padding=_scalar(tab, 0, b, 0), stride_w=_scalar(tab, 1, i, 0), stride_h=_scalar(tab, 2, i, 0),
                    filter_w=_scalar(tab, 3, i, 0), filter_h=_scalar(tab, 4, i, 0),
                    activation=ACTIVATIONS[_scalar(tab, 5, b, 0)])
    if op == "ADD":
        return dict(activation=ACTIVATIONS[_scalar(tab, 0, b, 0)])
    if op == "CONCATENATION":
        return dict(axis=_scalar(tab, 0, i, 0), activation=ACTIVATIONS[_scalar(tab, 1, b, 0)])
    if op == "RESIZE_BILINEAR":
        return dict(align_corners=bool(_scalar(tab, 2, N.BoolFlags, False)),
                    half_pixel_centers=bool(_scalar(tab, 3, N.BoolFlags, False)))
    if op == "DEPTH_TO_SPACE":
        return dict(block_size=_scalar(tab, 0, i, 0))
    if op == "RESHAPE":
        return dict(new_shape=_vector_np(tab, 0, np.int32).tolist())
    return {}


_INDEX_TYPES = {1: np.int32, 2: np.uint16, 3: np.uint8}  # SparseIndexVector union members


def _densify(values: np.ndarray, shape: tuple[int, ...], sparsity: Table) -> np.ndarray:
    """A sparse constant (SparsityParameters) as a dense array. Handles what TFLite's converter writes
    for pruned weights here: traversal order 0..n-1, no blocks, every dimension dense but the last,
    which is CSR (array_segments per row of the leading dimensions, array_indices the columns)."""
    order = _vector_np(sparsity, 0, np.int32).tolist()
    blocks = _vector_np(sparsity, 1, np.int32)
    dims = _vector_tables(sparsity, 2)
    formats = [_scalar(d, 0, N.Int8Flags, 0) for d in dims]
    if order != list(range(len(shape))) or blocks.size or formats != [0] * (len(shape) - 1) + [1]:
        raise ValueError(f"sparse tensor layout {order} {blocks.tolist()} {formats} is not supported")
    last = dims[-1]
    segments = _vector_np(_table(last, 3), 0, _INDEX_TYPES[_scalar(last, 2, N.Uint8Flags, 0)]).astype(np.int64)
    indices = _vector_np(_table(last, 5), 0, _INDEX_TYPES[_scalar(last, 4, N.Uint8Flags, 0)]).astype(np.int64)
    rows = int(np.prod(shape[:-1]))
    if segments.size != rows + 1 or indices.size != values.size:
        raise ValueError("sparse tensor: segment or index count does not match the shape")
    dense = np.zeros((rows, shape[-1]), values.dtype)
    row_of = np.repeat(np.arange(rows), np.diff(segments))
    dense[row_of, indices] = values
    return dense.reshape(shape)


@dataclasses.dataclass
class Graph:
    tensors: list[Tensor]
    operators: list[Operator]
    inputs: list[int]
    outputs: list[int]


def read_tflite(path: str) -> Graph:
    """The first subgraph of a .tflite file: tensors (constants decoded), operators, inputs, outputs."""
    buf = bytearray(open(path, "rb").read())
    model = Table(buf, flatbuffers.encode.Get(N.UOffsetTFlags.packer_type, buf, 0))
    codes = []
    for oc in _vector_tables(model, 1):
        code = _scalar(oc, 3, N.Int32Flags, 0)
        code = max(code, _scalar(oc, 0, N.Int8Flags, 0))  # deprecated_builtin_code for old files
        codes.append(code)
    buffers = [_vector_np(b, 0, np.uint8) for b in _vector_tables(model, 4)]
    sub = _vector_tables(model, 2)[0]
    tensors = []
    for t in _vector_tables(sub, 0):
        shape = tuple(int(v) for v in _vector_np(t, 0, np.int32))
        dtype = DTYPES[_scalar(t, 1, N.Int8Flags, 0)]
        raw = buffers[_scalar(t, 2, N.Uint32Flags, 0)]
        data = None
        if raw.size:
            values = raw.view(dtype)
            sparsity = _table(t, 6)
            data = values.reshape(shape) if sparsity is None else _densify(values, shape, sparsity)
        tensors.append(Tensor(_string(t, 3), shape, dtype, data))
    operators = []
    for o in _vector_tables(sub, 3):
        code = codes[_scalar(o, 0, N.Uint32Flags, 0)]
        if code not in OPS:
            raise ValueError(f"{path}: operator code {code} is not supported by this reader")
        op = OPS[code]
        operators.append(Operator(op, _vector_np(o, 1, np.int32).tolist(), _vector_np(o, 2, np.int32).tolist(),
                                  _options(op, _table(o, 4))))
    return Graph(tensors, operators, _vector_np(sub, 1, np.int32).tolist(), _vector_np(sub, 2, np.int32).tolist())
