#!/usr/bin/env python3
"""Converts the SSDLite person detector's cut TensorFlow graph to ONNX (for tract and ONNX Runtime).

Usage: convert_detector.py frozen_inference_graph.pb OUT.onnx

The frozen graph is a TensorFlow GraphDef protobuf. We read it with the protobuf runtime
that the onnx package already depends on, through a message schema written here for the
handful of GraphDef fields the network needs (node name, op, inputs, attributes; tensors,
shapes), so tensorflow is never installed.

The graph is cut (tract cannot run its TensorArray preprocessing loop; footsteps-vision
preprocesses in Rust, src/detect/ssd.rs) from the output of its preprocessing, `Preprocessor/sub` (the image resized to 300x300 and scaled
to [-1, 1], NHWC), to the raw box encodings `concat` [1, 1917, 1, 4] and class logits
`concat_1` [1, 1917, 2]. Every op the cut graph uses is translated:

  Conv2D, DepthwiseConv2dNative   -> Conv (NCHW; TF "SAME" pads made explicit, since TF puts
                                     the odd pixel of a stride-2 pad at the end)
  FusedBatchNorm, BiasAdd         -> folded into the preceding Conv's weights and bias
  Relu6                           -> Clip(0, 6)
  Add                             -> Add
  Shape, StridedSlice, Pack       -> evaluated here (the input shape is fixed), so that
  Reshape                         -> Transpose to NHWC + Reshape to a constant shape
  ConcatV2                        -> Concat
  Const, Identity                 -> initialisers

The ONNX graph has one input, `preprocessed` [1, 300, 300, 3] f32 (the same tensor tract
is fed), and the outputs `box_encodings` and `class_logits`, in TensorFlow's layout.
Any other op is an error, so a different graph fails loudly instead of converting wrongly.
"""

import sys

import numpy as np
import onnx
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from onnx import TensorProto, helper, numpy_helper

INPUT_NODE = "Preprocessor/sub"
OUTPUTS = {"concat": "box_encodings", "concat_1": "class_logits"}
INPUT_SHAPE_NHWC = (1, 300, 300, 3)
TF_DTYPES = {1: np.float32, 2: np.float64, 3: np.int32, 4: np.uint8, 9: np.int64, 10: np.bool_}


def graphdef_class():
    """A protobuf message class for the subset of tensorflow's GraphDef this script reads.

    Field numbers are those of tensorflow/core/framework/{graph,node_def,attr_value,tensor,
    tensor_shape}.proto; fields left out are skipped by the parser as unknown fields. Enums
    (DataType) are read as plain int32, which has the same wire format.
    """
    fdp = descriptor_pb2.FileDescriptorProto(name="footsteps_tf_subset.proto", package="tfsub", syntax="proto3")
    field = descriptor_pb2.FieldDescriptorProto
    rep, opt = field.LABEL_REPEATED, field.LABEL_OPTIONAL

    def message(name, fields, nested=()):
        m = fdp.message_type.add(name=name)
        for n in nested:
            m.nested_type.add().CopyFrom(n)
        for fname, number, ftype, label, type_name in fields:
            f = m.field.add(name=fname, number=number, type=ftype, label=label)
            if type_name:
                f.type_name = type_name

    message("Dim", [("size", 1, field.TYPE_INT64, opt, None)])
    message("Shape", [("dim", 2, field.TYPE_MESSAGE, rep, ".tfsub.Dim"), ("unknown_rank", 3, field.TYPE_BOOL, opt, None)])
    message("Tensor", [
        ("dtype", 1, field.TYPE_INT32, opt, None),
        ("tensor_shape", 2, field.TYPE_MESSAGE, opt, ".tfsub.Shape"),
        ("tensor_content", 4, field.TYPE_BYTES, opt, None),
        ("float_val", 5, field.TYPE_FLOAT, rep, None),
        ("int_val", 7, field.TYPE_INT32, rep, None),
        ("int64_val", 10, field.TYPE_INT64, rep, None),
    ])
    message("ListValue", [
        ("s", 2, field.TYPE_BYTES, rep, None),
        ("i", 3, field.TYPE_INT64, rep, None),
        ("f", 4, field.TYPE_FLOAT, rep, None),
    ])
    message("AttrValue", [
        ("list", 1, field.TYPE_MESSAGE, opt, ".tfsub.ListValue"),
        ("s", 2, field.TYPE_BYTES, opt, None),
        ("i", 3, field.TYPE_INT64, opt, None),
        ("f", 4, field.TYPE_FLOAT, opt, None),
        ("b", 5, field.TYPE_BOOL, opt, None),
        ("type", 6, field.TYPE_INT32, opt, None),
        ("tensor", 8, field.TYPE_MESSAGE, opt, ".tfsub.Tensor"),
    ])
    entry = descriptor_pb2.DescriptorProto(name="AttrEntry")
    entry.options.map_entry = True
    entry.field.add(name="key", number=1, type=field.TYPE_STRING, label=opt)
    entry.field.add(name="value", number=2, type=field.TYPE_MESSAGE, label=opt, type_name=".tfsub.AttrValue")
    message("Node", [
        ("name", 1, field.TYPE_STRING, opt, None),
        ("op", 2, field.TYPE_STRING, opt, None),
        ("input", 3, field.TYPE_STRING, rep, None),
        ("attr", 5, field.TYPE_MESSAGE, rep, ".tfsub.Node.AttrEntry"),
    ], nested=[entry])
    message("Graph", [("node", 1, field.TYPE_MESSAGE, rep, ".tfsub.Node")])
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fdp)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName("tfsub.Graph"))


def tensor_value(t):
    """A TensorProto as a numpy array."""
    if t.dtype not in TF_DTYPES:
        raise ValueError(f"unsupported tensor dtype {t.dtype}")
    dtype = TF_DTYPES[t.dtype]
    shape = [d.size for d in t.tensor_shape.dim]
    count = int(np.prod(shape)) if shape else 1
    if t.tensor_content:
        return np.frombuffer(t.tensor_content, dtype=dtype).reshape(shape).copy()
    values = {np.float32: t.float_val, np.int32: t.int_val, np.int64: t.int64_val}.get(dtype)
    if values is None:
        raise ValueError(f"tensor of dtype {t.dtype} without tensor_content")
    values = np.array(list(values), dtype=dtype)
    if values.size == count:
        return values.reshape(shape)
    if values.size == 1:  # TF stores a splat as a single value
        return np.full(shape, values[0], dtype=dtype)
    raise ValueError(f"tensor holds {values.size} values for shape {shape}")


def source(name):
    """The producing node of an input reference (`name`, `name:0`, `^name`)."""
    return name.lstrip("^").split(":")[0]


def same_pads(size, kernel, stride):
    """TF "SAME" padding of one spatial axis: (before, after, output size)."""
    out = -(-size // stride)
    total = max((out - 1) * stride + kernel - size, 0)
    return total // 2, total - total // 2, out


class Converter:
    """Walks the cut graph from its outputs and emits the ONNX nodes."""

    def __init__(self, graph):
        self.nodes = {n.name: n for n in graph.node}
        self.consts = {}  # node name -> numpy value (folded at conversion time)
        self.tensors = {}  # node name -> (onnx value name, layout "NCHW" | "TF", TF shape)
        self.onnx_nodes = []
        self.initialisers = []
        self.pending_conv = {}  # onnx value name -> index of its Conv in onnx_nodes, weights, bias

    def node(self, name):
        if name not in self.nodes:
            raise ValueError(f"the graph has no node {name}")
        return self.nodes[name]

    def fresh(self, base):
        return base.replace("/", "_") + f"_{len(self.onnx_nodes)}"

    def const(self, name):
        """The constant value of a node, or None when it depends on the input."""
        name = source(name)
        if name in self.consts:
            return self.consts[name]
        n = self.node(name)
        value = None
        if n.op == "Const":
            value = tensor_value(n.attr["value"].tensor)
        elif n.op == "Identity":
            value = self.const(n.input[0])
        elif n.op == "Shape":
            shape = self.shape_of(n.input[0])
            value = np.array(shape, dtype=TF_DTYPES[n.attr["out_type"].type] if "out_type" in n.attr else np.int32)
        elif n.op == "StridedSlice":
            value = self.strided_slice(n)
        elif n.op == "Pack":
            parts = [self.const(i) for i in n.input]
            if any(p is None for p in parts):
                return None
            value = np.stack(parts, axis=n.attr["axis"].i if "axis" in n.attr else 0)
        if value is not None:
            self.consts[name] = value
        return value

    def strided_slice(self, n):
        x, begin, end, strides = (self.const(i) for i in n.input)
        if x is None:
            return None
        for mask in ("ellipsis_mask", "new_axis_mask", "begin_mask", "end_mask"):
            if mask in n.attr and n.attr[mask].i:
                raise ValueError(f"StridedSlice {n.name}: {mask} is not supported")
        if x.ndim != 1 or len(begin) != 1:
            raise ValueError(f"StridedSlice {n.name}: only 1-D slices are supported")
        sliced = x[int(begin[0]):int(end[0]):int(strides[0])]
        shrink = n.attr["shrink_axis_mask"].i if "shrink_axis_mask" in n.attr else 0
        return sliced[0] if shrink & 1 else sliced

    def shape_of(self, name):
        """The TF (NHWC) shape of a computed tensor."""
        return self.tensor(name)[2]

    def emit(self, op, inputs, base, **attrs):
        out = self.fresh(base)
        self.onnx_nodes.append(helper.make_node(op, inputs, [out], name=out, **attrs))
        return out

    def initialiser(self, base, array):
        name = self.fresh(base) + "_const"
        self.initialisers.append(numpy_helper.from_array(np.ascontiguousarray(array), name))
        return name

    def tensor(self, name):
        """Converts the node `name` (once) and returns (onnx name, layout, TF shape)."""
        name = source(name)
        if name in self.tensors:
            return self.tensors[name]
        n = self.node(name)
        if name == INPUT_NODE:
            nchw = self.emit("Transpose", ["preprocessed"], "input_to_nchw", perm=[0, 3, 1, 2])
            result = (nchw, "NCHW", INPUT_SHAPE_NHWC)
        elif n.op == "Identity":
            result = self.tensor(n.input[0])
        elif n.op in ("Conv2D", "DepthwiseConv2dNative"):
            result = self.conv(n)
        elif n.op in ("FusedBatchNorm", "FusedBatchNormV3"):
            result = self.batch_norm(n)
        elif n.op == "BiasAdd":
            result = self.bias_add(n)
        elif n.op == "Relu6":
            x, layout, shape = self.tensor(n.input[0])
            lo = self.initialiser("zero", np.array(0.0, np.float32))
            hi = self.initialiser("six", np.array(6.0, np.float32))
            result = (self.emit("Clip", [x, lo, hi], n.name), layout, shape)
        elif n.op == "Add":
            (a, la, sa), (b, lb, sb) = self.tensor(n.input[0]), self.tensor(n.input[1])
            if la != lb or sa != sb:
                raise ValueError(f"Add {n.name}: operands {sa} and {sb} differ")
            result = (self.emit("Add", [a, b], n.name), la, sa)
        elif n.op == "Reshape":
            result = self.reshape(n)
        elif n.op == "ConcatV2":
            result = self.concat(n)
        else:
            raise ValueError(f"node {n.name}: op {n.op} is not supported by this converter")
        self.tensors[name] = result
        return result

    def check_nhwc(self, n):
        if "data_format" in n.attr and n.attr["data_format"].s not in (b"NHWC", b""):
            raise ValueError(f"{n.name}: data_format {n.attr['data_format'].s!r} is not supported")

    def conv(self, n):
        self.check_nhwc(n)
        x, layout, (batch, h, w, c) = self.tensor(n.input[0])
        if layout != "NCHW":
            raise ValueError(f"{n.name}: input is not a feature map")
        weights = self.const(n.input[1])
        if weights is None:
            raise ValueError(f"{n.name}: weights are not constant")
        strides = list(n.attr["strides"].list.i)
        dilations = list(n.attr["dilations"].list.i) if "dilations" in n.attr else [1, 1, 1, 1]
        if strides[0] != 1 or strides[3] != 1 or strides[1] != strides[2] or any(d != 1 for d in dilations):
            raise ValueError(f"{n.name}: strides {strides} / dilations {dilations} not supported")
        stride = strides[1]
        kh, kw = weights.shape[0], weights.shape[1]
        padding = n.attr["padding"].s
        if padding == b"SAME":
            top, bottom, oh = same_pads(h, kh, stride)
            left, right, ow = same_pads(w, kw, stride)
        elif padding == b"VALID":
            top = bottom = left = right = 0
            oh, ow = (h - kh) // stride + 1, (w - kw) // stride + 1
        else:
            raise ValueError(f"{n.name}: padding {padding!r} not supported")
        if n.op == "Conv2D":
            oihw = weights.transpose(3, 2, 0, 1)  # HWIO -> OIHW
            group, out_c = 1, weights.shape[3]
        else:
            multiplier = weights.shape[3]
            # HW C M -> (C·M) 1 H W, output channel c·M + m as TensorFlow orders them.
            oihw = weights.transpose(2, 3, 0, 1).reshape(c * multiplier, 1, kh, kw)
            group, out_c = c, c * multiplier
        out = self.fresh(n.name)
        index = len(self.onnx_nodes)
        self.onnx_nodes.append(None)  # filled once the weights know their folds
        self.pending_conv[out] = [index, x, oihw.astype(np.float32), np.zeros(out_c, np.float32),
                                  dict(group=group, strides=[stride, stride], pads=[top, left, bottom, right],
                                       kernel_shape=[kh, kw]), out]
        return out, "NCHW", (batch, oh, ow, out_c)

    def foldable(self, x, n):
        if x not in self.pending_conv:
            raise ValueError(f"{n.name}: {n.op} does not follow a convolution")
        return self.pending_conv[x]

    def batch_norm(self, n):
        self.check_nhwc(n)
        x, layout, shape = self.tensor(n.input[0])
        conv = self.foldable(x, n)
        gamma, beta, mean, var = (self.const(i) for i in n.input[1:5])
        if any(v is None for v in (gamma, beta, mean, var)):
            raise ValueError(f"{n.name}: batch-norm parameters are not constant")
        eps = n.attr["epsilon"].f if "epsilon" in n.attr else 1e-3
        k = gamma / np.sqrt(var + eps)
        conv[2] = conv[2] * k.reshape(-1, 1, 1, 1)
        conv[3] = (conv[3] - mean) * k + beta
        return x, layout, shape

    def bias_add(self, n):
        self.check_nhwc(n)
        x, layout, shape = self.tensor(n.input[0])
        conv = self.foldable(x, n)
        bias = self.const(n.input[1])
        if bias is None:
            raise ValueError(f"{n.name}: bias is not constant")
        conv[3] = conv[3] + bias
        return x, layout, shape

    def reshape(self, n):
        x, layout, shape = self.tensor(n.input[0])
        target = self.const(n.input[1])
        if target is None:
            raise ValueError(f"{n.name}: target shape is not constant")
        if layout == "NCHW":
            x = self.emit("Transpose", [x], n.name + "_to_nhwc", perm=[0, 2, 3, 1])
        target = [int(v) for v in target]
        total = int(np.prod(shape))
        if -1 in target:
            known = int(np.prod([v for v in target if v != -1]))
            target[target.index(-1)] = total // known
        if int(np.prod(target)) != total:
            raise ValueError(f"{n.name}: cannot reshape {shape} to {target}")
        out = self.emit("Reshape", [x, self.initialiser("shape", np.array(target, np.int64))], n.name)
        return out, "TF", tuple(target)

    def concat(self, n):
        parts = [self.tensor(i) for i in n.input[:-1]]
        axis = int(self.const(n.input[-1]))
        if any(layout != "TF" for _, layout, _ in parts):
            raise ValueError(f"{n.name}: concatenating feature maps is not supported")
        shape = list(parts[0][2])
        shape[axis] = sum(p[2][axis] for p in parts)
        return self.emit("Concat", [p[0] for p in parts], n.name, axis=axis), "TF", tuple(shape)

    def finish(self):
        for index, x, weights, bias, attrs, out in self.pending_conv.values():
            w = self.initialiser(out + "_w", weights)
            b = self.initialiser(out + "_b", bias.astype(np.float32))
            self.onnx_nodes[index] = helper.make_node("Conv", [x, w, b], [out], name=out, **attrs)


def convert(pb_path):
    graph = graphdef_class()()
    with open(pb_path, "rb") as f:
        graph.ParseFromString(f.read())
    conv = Converter(graph)
    outputs = []
    for tf_name, onnx_name in OUTPUTS.items():
        value, _, shape = conv.tensor(tf_name)
        conv.onnx_nodes.append(helper.make_node("Identity", [value], [onnx_name], name=onnx_name))
        outputs.append(helper.make_tensor_value_info(onnx_name, TensorProto.FLOAT, list(shape)))
    conv.finish()
    inputs = [helper.make_tensor_value_info("preprocessed", TensorProto.FLOAT, list(INPUT_SHAPE_NHWC))]
    g = helper.make_graph(conv.onnx_nodes, "ssdlite_mobilenet_v2_person", inputs, outputs, conv.initialisers)
    model = helper.make_model(g, opset_imports=[helper.make_opsetid("", 13)], producer_name="footsteps convert_detector.py")
    model.ir_version = 8
    onnx.checker.check_model(model, full_check=True)
    return model


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    model = convert(sys.argv[1])
    tmp = sys.argv[2] + ".part"
    onnx.save(model, tmp)
    import os

    os.replace(tmp, sys.argv[2])
    convs = sum(1 for n in model.graph.node if n.op_type == "Conv")
    print(f"convert_detector: {len(model.graph.node)} nodes ({convs} convolutions) -> {sys.argv[2]}")


if __name__ == "__main__":
    main()
