"""Write an :class:`OnnxGraph` as an ONNX file and check it: onnxruntime's outputs against torch's.

The file is written with torch's TorchScript-based exporter (``dynamo=False`` where the argument
exists: it needs no extra package and handles ``roi_align``), then every sample is run through
onnxruntime (CPU) and through the graph's torch reference; the largest absolute difference per output
is recorded with the tolerance. ``onnx`` and ``onnxruntime`` are the ``export`` extra.
"""

from __future__ import annotations

import inspect
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch

from lcdicd_zoo.errors import UserError
from lcdicd_zoo.export.graph import OnnxGraph
from lcdicd_zoo.store.digest import sha256_file


def require_runtime() -> None:
    """UserError unless onnx and onnxruntime are installed."""
    missing = []
    for name in ("onnx", "onnxruntime"):
        try:
            __import__(name)
        except ImportError:
            missing.append(name)
    if missing:
        raise UserError(
            f"export needs {' and '.join(missing)}: pip install 'lcdicd_zoo[export]' (or onnx onnxruntime)"
        )


def _shape(value_info: Any) -> list[int | str]:
    dims = value_info.type.tensor_type.shape.dim
    return [d.dim_param if d.dim_param else int(d.dim_value) for d in dims]


def _dtype(value_info: Any) -> str:
    import onnx

    return onnx.helper.tensor_dtype_to_np_dtype(value_info.type.tensor_type.elem_type).name


def write_onnx(graph: OnnxGraph, path: Path, opset: int) -> None:
    kwargs: dict[str, Any] = {}
    if "dynamo" in inspect.signature(torch.onnx.export).parameters:
        kwargs["dynamo"] = False
    path.parent.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the exporter's deprecation and tracer notes
        torch.onnx.export(
            graph.module.eval(),
            graph.samples[0],
            str(path),
            input_names=list(graph.input_names),
            output_names=list(graph.output_names),
            dynamic_axes=graph.dynamic_axes or None,
            opset_version=opset,
            **kwargs,
        )


def export_graph(graph: OnnxGraph, out: Path, opset: int, atol: float) -> dict[str, Any]:
    """Write ``<out>/<name>.onnx``, check it on every sample; the manifest's record of the file."""
    import onnx
    import onnxruntime as ort

    path = out / f"{graph.name}.onnx"
    write_onnx(graph, path, opset)
    model = onnx.load(str(path))
    onnx.checker.check_model(model)
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    worst = dict.fromkeys(graph.output_names, 0.0)
    scale = dict.fromkeys(graph.output_names, 0.0)
    with torch.no_grad():
        for sample in graph.samples:
            feeds = {name: t.numpy() for name, t in zip(graph.input_names, sample, strict=True)}
            got = session.run(list(graph.output_names), feeds)
            want = [t.detach().cpu().numpy() for t in graph.reference(*sample)]
            for name, g, w in zip(graph.output_names, got, want, strict=True):
                if g.shape != w.shape:
                    raise UserError(f"{path}: output {name!r} has shape {g.shape}, torch gives {w.shape}")
                worst[name] = max(worst[name], float(np.max(np.abs(g - w))) if w.size else 0.0)
                scale[name] = max(scale[name], float(np.max(np.abs(w))) if w.size else 0.0)
    passed = all(v <= atol for v in worst.values())
    return {
        "file": path.name,
        "sha256": sha256_file(path),
        "description": graph.description,
        "inputs": [{"name": i.name, "dtype": _dtype(i), "shape": _shape(i)} for i in model.graph.input],
        "outputs": [{"name": o.name, "dtype": _dtype(o), "shape": _shape(o)} for o in model.graph.output],
        "parity": {
            "samples": len(graph.samples),
            "max_abs_diff": worst,
            "max_abs_value": scale,
            "atol": atol,
            "passed": passed,
        },
        **({"extra": graph.extra} if graph.extra else {}),
    }
