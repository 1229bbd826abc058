"""The torch modules that are exported: each takes a decoded image and does every step eval does.

- :class:`FeatureGraph`: RGB uint8 (H, W, 3) image + (n, 4) boxes -> (n, D) features: to [0, 1]
  floats, one ``roi_align`` crop-and-resize per box to the extractor's input size
  (:func:`lcdicd_zoo.data.tensors.crop_boxes`), the extractor's forward.
- :class:`ReconstructionErrorGraph`: RGB uint8 (H, W, 3) -> (H, W) LoC of one autoencoder: area
  resize to the AE's input size, reconstruction, L2 norm over colour channels, bilinear resize back.
  The area resize is two constant matrices (:class:`AreaResize`), so the graph has a fixed input size.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor, nn

from lcdicd_zoo.data.tensors import crop_boxes, to_tensor
from lcdicd_zoo.export.graph import ExportSamples, OnnxGraph


def image_to_float(image: Tensor) -> Tensor:
    """RGB uint8 (H, W, 3) -> float (1, 3, H, W) in [0, 1], as :func:`lcdicd_zoo.data.tensors.to_tensor`."""
    return image.permute(2, 0, 1).unsqueeze(0).float() / 255.0


class FeatureGraph(nn.Module):
    """``forward(image, boxes)``: the features of ``boxes`` of one image, by ``encode`` on their crops."""

    def __init__(self, encode: nn.Module | Callable[[Tensor], Tensor], input_size: tuple[int, int]) -> None:
        super().__init__()
        self.encode = encode
        self.input_size = (int(input_size[0]), int(input_size[1]))

    def forward(self, image: Tensor, boxes: Tensor) -> Tensor:
        return self.encode(crop_boxes(image_to_float(image), boxes, self.input_size))


def feature_graph(
    name: str, encode: nn.Module, input_size: tuple[int, int], samples: ExportSamples, description: str
) -> OnnxGraph:
    """The graph of a feature extractor (``encode``: crops in [0, 1] -> features), checked against the
    torch path of the map index: the same crops through the same module."""
    graph = FeatureGraph(encode, input_size).eval()

    def reference(image: Tensor, boxes: Tensor) -> list[Tensor]:
        crops = crop_boxes(to_tensor(image.numpy())[None], boxes, graph.input_size)
        return [encode(crops)]

    return OnnxGraph(
        name=name,
        module=graph,
        input_names=("image", "boxes"),
        output_names=("features",),
        samples=[
            (torch.from_numpy(np.ascontiguousarray(im)), b)
            for im, b in zip(samples.images, samples.boxes, strict=True)
        ],
        reference=reference,
        description=description,
        dynamic_axes={
            "image": {0: "height", 1: "width"},
            "boxes": {0: "n_boxes"},
            "features": {0: "n_boxes"},
        },
    )


def area_matrix(n_in: int, n_out: int) -> Tensor:
    """(n_out, n_in): row i averages inputs [floor(i n_in / n_out), ceil((i + 1) n_in / n_out)), which
    is ``F.interpolate(mode="area")`` (adaptive average pooling) along one axis."""
    m = torch.zeros(n_out, n_in)
    for i in range(n_out):
        start, end = (i * n_in) // n_out, -(-((i + 1) * n_in) // n_out)
        m[i, start:end] = 1.0 / (end - start)
    return m


class AreaResize(nn.Module):
    """(B, C, H, W) -> (B, C, h, w) area resize for one fixed input size, as two matrix products."""

    def __init__(self, in_size: tuple[int, int], out_size: tuple[int, int]) -> None:
        super().__init__()
        self.register_buffer("rows", area_matrix(in_size[0], out_size[0]))
        self.register_buffer("cols", area_matrix(in_size[1], out_size[1]).t().contiguous())

    def forward(self, x: Tensor) -> Tensor:
        return self.rows @ x @ self.cols


class ReconstructionErrorGraph(nn.Module):
    """``forward(image)``: (H, W) reconstruction error of ``ae`` for an RGB uint8 (H, W, 3) image of a
    fixed size: the AE baseline's LoC (docs/architecture.md §6.7) for one cluster's AE."""

    def __init__(self, ae: nn.Module, ae_size: tuple[int, int], image_size: tuple[int, int]) -> None:
        super().__init__()
        self.ae, self.image_size = ae, (int(image_size[0]), int(image_size[1]))
        self.down = AreaResize(self.image_size, ae_size)

    def forward(self, image: Tensor) -> Tensor:
        small = self.down(image_to_float(image))
        err = torch.linalg.vector_norm(small - self.ae(small).reconstruction, dim=1)
        return F.interpolate(err[None], size=self.image_size, mode="bilinear", align_corners=False)[0, 0]
