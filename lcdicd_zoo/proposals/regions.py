"""``proposal=regions``: training-free object-like regions (OpenCV MSER), scored, NMS, top-K, plus grid5.

Per image (uint8, rounded from [0, 1]): MSER (both polarities) on the grey image and, with
``colour=true``, on each RGB channel; each region's bounding box (``[x, x + w) x [y, y + h)``, pixel
edges) is kept when its area is within ``[min_area, max_area]`` (fractions of the image) and its
longer side at most ``max_aspect`` times the shorter. Score = contrast with the surroundings: the L2
norm over RGB of (mean inside the box − mean of the ring that the box grown by ``ring`` of its size on
every side adds, clipped to the image), from one integral image. Then torchvision NMS at ``nms_iou``
and the ``top_k`` best; boxes = grid5's six (box 0 the full image), then these, best first.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Annotated, Any, ClassVar

import cv2
import numpy as np
import torch
from torch import Tensor
from torchvision.ops import nms

from lcdicd_zoo.markers import Max, Min, NonNegativeInt, Positive, PositiveInt, Unit
from lcdicd_zoo.proposals.base import as_boxes, grid5_rows


def box_means(integral: Tensor, boxes: Tensor) -> Tensor:
    """(H + 1, W + 1, C) integral image (float64), (k, 4) integer XYXY boxes -> (k, C) mean per box."""
    x0, y0, x1, y1 = boxes.long().unbind(dim=1)
    total = integral[y1, x1] - integral[y0, x1] - integral[y1, x0] + integral[y0, x0]
    area = ((x1 - x0) * (y1 - y0)).clamp_min(1).to(total.dtype)
    return total / area[:, None]


def contrast_scores(image: Tensor, boxes: Tensor, ring: float) -> Tensor:
    """(3, H, W) image, (k, 4) integer XYXY boxes -> (k,) L2 contrast between each box and its ring."""
    h, w = image.shape[-2:]
    pixels = image.permute(1, 2, 0).to(torch.float64)
    integral = torch.zeros(h + 1, w + 1, pixels.shape[2], dtype=torch.float64)
    integral[1:, 1:] = pixels.cumsum(0).cumsum(1)
    b = boxes.to(torch.float64)
    grow = torch.stack([b[:, 2] - b[:, 0], b[:, 3] - b[:, 1]], dim=1).repeat(1, 2) * ring
    outer = torch.cat([b[:, :2] - grow[:, :2], b[:, 2:] + grow[:, 2:]], dim=1).round()
    outer = torch.stack(
        [outer[:, 0].clamp(0, w), outer[:, 1].clamp(0, h), outer[:, 2].clamp(0, w), outer[:, 3].clamp(0, h)],
        dim=1,
    )

    def sums(bx: Tensor) -> tuple[Tensor, Tensor]:
        x0, y0, x1, y1 = bx.long().unbind(dim=1)
        s = integral[y1, x1] - integral[y0, x1] - integral[y1, x0] + integral[y0, x0]
        return s, ((x1 - x0) * (y1 - y0)).to(torch.float64)

    s_in, a_in = sums(b)
    s_out, a_out = sums(outer)
    ring_area = (a_out - a_in).clamp_min(1)[:, None]
    inside = s_in / a_in.clamp_min(1)[:, None]
    around = (s_out - s_in) / ring_area
    score = (inside - around).norm(dim=1)
    return torch.where(a_out > a_in, score, torch.zeros_like(score))  # no ring (the whole image): 0


@dataclass(frozen=True)
class RegionProposals:
    """grid5 plus at most ``top_k`` MSER region boxes, by contrast, after NMS."""

    top_k: NonNegativeInt = 20  # most region boxes per image (after NMS)
    delta: PositiveInt = 5  # MSER stability step (grey levels)
    min_area: Unit = 0.002  # smallest box, fraction of the image area
    max_area: Annotated[float, Min(0, open=True), Max(1)] = 0.25  # largest box, fraction of the image area
    max_aspect: Annotated[float, Min(1)] = 4.0  # longer side / shorter side at most
    nms_iou: Unit = 0.5  # boxes overlapping a better one by more than this IoU are dropped
    ring: Positive = 0.5  # the surroundings: the box grown by this fraction of its size per side
    colour: bool = True  # MSER on each RGB channel too, not only on the grey image

    reads_image: ClassVar[bool] = True
    reads_ground_truth: ClassVar[bool] = False

    def candidates(self, image: Tensor) -> Tensor:
        """(k, 4) integer XYXY boxes of the MSER regions that pass the size and aspect filters."""
        h, w = int(image.shape[-2]), int(image.shape[-1])
        rgb = (image.clamp(0, 1) * 255).round().to(torch.uint8).permute(1, 2, 0).contiguous().numpy()
        planes = [cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)]
        if self.colour:
            planes += [np.ascontiguousarray(rgb[:, :, c]) for c in range(3)]
        area = h * w
        mser = cv2.MSER_create(
            delta=int(self.delta),
            min_area=max(1, int(self.min_area * area)),
            max_area=max(2, int(np.ceil(self.max_area * area))),
        )
        found = [mser.detectRegions(p)[1] for p in planes]  # (k, 4) xywh per plane
        xywh = np.concatenate([np.asarray(f, dtype=np.int64).reshape(-1, 4) for f in found])  # () when none
        boxes = torch.from_numpy(np.unique(xywh, axis=0)).reshape(-1, 4)
        bw, bh = boxes[:, 2], boxes[:, 3]
        frac = (bw * bh).double() / area
        longer, shorter = torch.maximum(bw, bh).double(), torch.minimum(bw, bh).clamp_min(1).double()
        keep = (frac >= self.min_area) & (frac <= self.max_area) & (longer <= self.max_aspect * shorter)
        boxes = boxes[keep]
        return torch.cat([boxes[:, :2], boxes[:, :2] + boxes[:, 2:]], dim=1)

    def scored(self, image: Tensor) -> tuple[Tensor, Tensor]:
        """The kept boxes (k, 4) and their scores (k,), best first (after NMS and top-K)."""
        boxes = self.candidates(image)
        if boxes.numel() == 0:
            return boxes.double(), torch.zeros(0, dtype=torch.float64)
        scores = contrast_scores(image.cpu(), boxes, self.ring)
        keep = nms(boxes.double(), scores, self.nms_iou)[: self.top_k]  # by score, best first
        return boxes[keep].double(), scores[keep]

    def boxes(self, image: Tensor, annotations: Sequence[Any] | None = None) -> Tensor:
        h, w = int(image.shape[-2]), int(image.shape[-1])
        regions, _ = self.scored(image)
        return as_boxes(torch.cat([torch.tensor(grid5_rows(w, h), dtype=torch.float64), regions]))
