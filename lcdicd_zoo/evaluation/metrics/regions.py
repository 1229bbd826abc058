"""The ground truth of a query in pixels: each annotation's region and their union.

An annotation's region is its ``segmentation`` mask where it has one (format 1.1), else the pixels
of its box (the pixel rule of :mod:`lcdicd_zoo.data.boxes`). The pixel metrics, AUPRO and region AP
read these; top-X accuracy and box AP read the boxes.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import torch
from torch import Tensor

from lcdicd_zoo.data.boxes import box_pixel_ranges
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.masks import segmentation_mask


@dataclass(frozen=True)
class QueryTruth:
    """``boxes`` (n, 4) float64 COCO boxes, ``regions`` (n, H, W) bool, ``union`` (H, W) bool."""

    boxes: Tensor
    regions: Tensor
    union: Tensor


def box_regions(boxes: Tensor, height: int, width: int) -> Tensor:
    """(n, H, W) bool: the pixels of each box (rows-in x cols-in, broadcast; no loop over boxes)."""
    r = box_pixel_ranges(boxes, height, width)
    rows = torch.arange(height)[None, :, None]
    cols = torch.arange(width)[None, None, :]
    in_rows = (rows >= r[:, 1, None, None]) & (rows < r[:, 3, None, None])
    in_cols = (cols >= r[:, 0, None, None]) & (cols < r[:, 2, None, None])
    return in_rows & in_cols


def query_truth(bench: Benchmark, query_id: int) -> QueryTruth:
    """The regions of a query's annotations (segmentation where given, else box) and their union."""
    rec = bench.image(query_id)
    anns = bench.annotations_of(query_id)
    boxes = torch.tensor([a.bbox for a in anns], dtype=torch.float64).reshape(len(anns), 4)
    regions = box_regions(boxes, rec.height, rec.width)
    for i, a in enumerate(anns):  # decoding is per annotation; the few with a mask replace their box
        if a.segmentation is not None:
            regions[i] = torch.from_numpy(segmentation_mask(a.segmentation, rec.height, rec.width))
    union = regions.any(dim=0) if len(anns) else torch.zeros((rec.height, rec.width), dtype=torch.bool)
    return QueryTruth(boxes, regions, union)


def uses_segmentation(bench: Benchmark, query_ids: Iterable[int]) -> bool:
    """Whether any annotation of these queries carries a segmentation (then mask AP is reported)."""
    return any(a.segmentation is not None for q in query_ids for a in bench.annotations_of(q))
