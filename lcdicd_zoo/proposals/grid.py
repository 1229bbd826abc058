"""Unsupervised grid proposals (``grid5``, the paper's; ``full``, the no-parts ablation) and batch cropping.

A proposal method is a callable ``(width, height) -> (n, 4)`` float XYXY tensor in pixel coordinates
(pixel (u, v) spans [u, u+1) x [v, v+1), the convention of :mod:`lcdicd_zoo.data.boxes`), with box 0
always the full image and ``n == num_boxes`` fixed, so every image of one size has the same boxes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import torch
from torch import Tensor
from torchvision.ops import roi_align


def _boxes(rows: list[list[float]]) -> Tensor:
    # fractions are computed in float64 and rounded once into the default dtype
    return torch.tensor(rows, dtype=torch.float64).to(torch.get_default_dtype())


@dataclass(frozen=True)
class Grid5Proposals:
    """The full image plus five 2/3-size boxes (docs/architecture.md §6.1): centre, top-left,
    top-right, bottom-left, bottom-right, in that order — six OPRs ("a size-six BoLF")."""

    num_boxes: ClassVar[int] = 6

    def __call__(self, width: int, height: int) -> Tensor:
        w, h = float(width), float(height)
        return _boxes(
            [
                [0.0, 0.0, w, h],
                [w / 3, h / 3, 2 * w / 3, 2 * h / 3],
                [0.0, 0.0, 2 * w / 3, 2 * h / 3],
                [w / 3, 0.0, w, 2 * h / 3],
                [0.0, h / 3, 2 * w / 3, h],
                [w / 3, h / 3, w, h],
            ]
        )


@dataclass(frozen=True)
class FullImageProposals:
    """The full image only: the no-parts ablation (ICD then gives one LoC value per image)."""

    num_boxes: ClassVar[int] = 1

    def __call__(self, width: int, height: int) -> Tensor:
        return _boxes([[0.0, 0.0, float(width), float(height)]])


def crop_boxes(images: Tensor, boxes: Tensor, out_size: tuple[int, int]) -> Tensor:
    """Crop every box of every image and resize it to ``out_size = (h, w)``, in one ``roi_align`` call.

    ``images`` (B, C, H, W) float; ``boxes`` (n, 4) XYXY shared by all images, or (B, n, 4) per image.
    Returns (B * n, C, h, w), image-major: row ``b * n + j`` is box ``j`` of image ``b``.

    Sampling (``torchvision.ops.roi_align``, ``aligned=True``, adaptive ``sampling_ratio``): the box is
    split into h x w equal bins; each output pixel is the mean of ceil(box_h / h) x ceil(box_w / w)
    bilinear samples spread evenly over its bin, with pixel (u, v) centred at (u + 0.5, v + 0.5). So
    an integer box at its own size is an exact copy, an integer downscale is area averaging, an upscale
    is bilinear; samples beyond the outermost pixel centres take the edge pixel's value.
    """
    if images.ndim != 4:
        raise ValueError(f"images must be (B, C, H, W), got shape {tuple(images.shape)}")
    b = images.shape[0]
    boxes = torch.as_tensor(boxes, device=images.device).to(images.dtype)
    if boxes.ndim == 2:
        boxes = boxes.unsqueeze(0).expand(b, -1, -1)
    if boxes.ndim != 3 or boxes.shape[0] != b or boxes.shape[-1] != 4:
        raise ValueError(f"boxes must be (n, 4) or ({b}, n, 4), got shape {tuple(boxes.shape)}")
    n = boxes.shape[1]
    batch_index = torch.arange(b, device=images.device, dtype=images.dtype).repeat_interleave(n)
    rois = torch.cat([batch_index[:, None], boxes.reshape(b * n, 4)], dim=1)  # (B*n, 5), image-major
    return roi_align(
        images, rois, output_size=tuple(out_size), spatial_scale=1.0, sampling_ratio=-1, aligned=True
    )
