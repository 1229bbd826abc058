"""Images as tensors: the one conversion and the one crop every consumer uses (no Lightning, no Dataset)."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
import torch
from torch import Tensor
from torchvision.ops import roi_align


def to_tensor(rgb: np.ndarray, image_size: Sequence[int] | None = None) -> torch.Tensor:
    """RGB uint8 (H, W, 3) -> float (3, h, w) in [0, 1], resized (area interpolation) to (h, w) if given."""
    if image_size is not None:
        h, w = int(image_size[0]), int(image_size[1])
        if rgb.shape[:2] != (h, w):
            rgb = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
    return torch.from_numpy(np.ascontiguousarray(rgb)).permute(2, 0, 1).float().div_(255.0)


def crop_boxes(images: Tensor, boxes: Tensor, out_size: tuple[int, int]) -> Tensor:
    """Crop every box of every image and resize it to ``out_size = (h, w)``, in one ``roi_align`` call.

    ``images`` (B, C, H, W) float; ``boxes`` (n, 4) XYXY shared by all images, (B, n, 4) per image, or
    a list of B ``(n_b, 4)`` tensors (a count per image). Returns (B * n, C, h, w) (or (sum n_b, ...)),
    image-major: row ``b * n + j`` is box ``j`` of image ``b``.

    Sampling (``torchvision.ops.roi_align``, ``aligned=True``, adaptive ``sampling_ratio``): the box is
    split into h x w equal bins; each output pixel is the mean of ceil(box_h / h) x ceil(box_w / w)
    bilinear samples spread evenly over its bin, with pixel (u, v) centred at (u + 0.5, v + 0.5). So
    an integer box at its own size is an exact copy, an integer downscale is area averaging, an upscale
    is bilinear; samples beyond the outermost pixel centres take the edge pixel's value.
    """
    if images.ndim != 4:
        raise ValueError(f"images must be (B, C, H, W), got shape {tuple(images.shape)}")
    b = images.shape[0]
    if isinstance(boxes, (list, tuple)):  # ragged: one (n_b, 4) tensor per image
        if len(boxes) != b or any(x.ndim != 2 or x.shape[-1] != 4 for x in boxes):
            raise ValueError(f"boxes must be a list of {b} (n_b, 4) tensors")
        counts = torch.tensor([x.shape[0] for x in boxes], device=images.device)
        batch_index = torch.arange(b, device=images.device, dtype=images.dtype).repeat_interleave(counts)
        flat = torch.cat([x.to(device=images.device, dtype=images.dtype) for x in boxes])
        rois = torch.cat([batch_index[:, None], flat], dim=1)
        return roi_align(
            images, rois, output_size=tuple(out_size), spatial_scale=1.0, sampling_ratio=-1, aligned=True
        )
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
