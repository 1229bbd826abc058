"""ONNX export: graphs with their pre- and post-processing inside, checked against torch with onnxruntime.

A model joins by giving its trainable an ``onnx_graphs(folder, samples)`` method (the
:class:`Exportable` protocol) that returns :class:`OnnxGraph` descriptions; any feature extractor is
exported through :func:`feature_graph`. ``python -m lcdicd_zoo export`` does the rest: the files,
the parity check on real benchmark images and the manifest (docs/architecture.md §10).
"""

from lcdicd_zoo.export.graph import Exportable, ExportSamples, OnnxGraph
from lcdicd_zoo.export.wrappers import AreaResize, FeatureGraph, ReconstructionErrorGraph, feature_graph

__all__ = [
    "AreaResize",
    "ExportSamples",
    "Exportable",
    "FeatureGraph",
    "OnnxGraph",
    "ReconstructionErrorGraph",
    "feature_graph",
]
