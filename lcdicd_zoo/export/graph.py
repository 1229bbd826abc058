"""What an exportable model hands the exporter: one :class:`OnnxGraph` per ONNX file."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np
from torch import Tensor, nn


@dataclass(frozen=True)
class ExportSamples:
    """Real benchmark images to export with and check on: RGB uint8 (H, W, 3), and each one's OPR boxes."""

    image_ids: list[int]
    images: list[np.ndarray]
    boxes: list[Tensor]  # (n, 4) XYXY from the configured proposal method, per image


@dataclass
class OnnxGraph:
    """One ONNX file: a torch module with its pre- and post-processing inside, and how to check it.

    ``samples`` are input tuples (the first is the export's example input); ``reference`` computes the
    same outputs by the package's own torch path (what eval runs), which the onnxruntime outputs must
    match within the exporter's tolerance.
    """

    name: str  # the file is <name>.onnx
    module: nn.Module
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    samples: list[tuple[Tensor, ...]]
    reference: Callable[..., Sequence[Tensor]]
    description: str
    dynamic_axes: dict[str, dict[int, str]] = field(default_factory=dict)
    extra: dict = field(default_factory=dict)  # recorded in the manifest as is (e.g. the AE's cluster)


class Exportable(Protocol):
    """A trainable model the ``export`` command can write as ONNX."""

    def onnx_graphs(self, folder: Path, samples: ExportSamples) -> list[OnnxGraph]:
        """The graphs of the model exported in ``folder`` (its cache entry), with ``samples`` to check."""
        ...
