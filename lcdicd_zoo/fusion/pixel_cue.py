"""A per-pixel cue inside the boxes (docs/architecture.md §6.16): ``fusion=<rule>_cells``.

A feature whose vector is a flattened ``(C, h, w)`` map (``cell_layout``: the generic AE's bottleneck,
a thumbnail's pixels) already holds an ``h x w`` grid of cells per part. For each query part ``j`` and
hypothesis ``y`` the part it matched (its nearest of that hypothesis's parts, the one its rank
counts) is compared cell by cell, ``e[y, j, c] = |x_j[:, c] - f_yk*[:, c]|``, each cell pasted onto the
pixels of box ``j`` it covers (roi_align's bins: pixel ``u`` of box ``[x0, x1)`` is in bin
``floor((u + 0.5 - x0) / (x1 - x0) * w)``, clamped), and averaged over the covering boxes:
``cue_y[p]``. The box rule's LoC is then scaled, ``LoC_y[p] * (1 + weight * cue_y[p] / max cue)``
(the max over the query's hypotheses and pixels, so pooling still compares like with like), so pixels
of one box block are no longer all tied and the top-X cut takes the most-changed cells first.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch
from torch import Tensor

from lcdicd_zoo.data.boxes import box_pixel_ranges
from lcdicd_zoo.fusion.rank_fusion import BoxFusion
from lcdicd_zoo.markers import Weight


def cell_distances(query_feats: Tensor, matched_feats: Tensor, layout: tuple[int, int, int]) -> Tensor:
    """(n, D) query parts, (Y, n, D) their matched parts -> (Y, n, h, w) L2 distances per cell."""
    c, h, w = layout
    n = query_feats.shape[0]
    q = query_feats.reshape(1, n, c, h, w)
    m = matched_feats.reshape(-1, n, c, h, w)
    return (q - m).square().sum(dim=2).sqrt()


def paste_cells(boxes: Tensor, cells: Tensor, height: int, width: int) -> Tensor:
    """(n, 4) XYXY boxes, (Y, n, h, w) per-cell values -> (Y, H, W): each pixel the mean over the boxes
    holding it (pixel-centre rule) of the value of the box's cell it lies in; 0 where no box holds it."""
    b = boxes.to(torch.float64)
    xywh = torch.cat([b[:, :2], b[:, 2:] - b[:, :2]], dim=1)
    u0, v0, u1, v1 = box_pixel_ranges(xywh, height, width).to(boxes.device).unbind(dim=1)
    _, n, h, w = cells.shape
    u = torch.arange(width, device=boxes.device, dtype=torch.float64)[None, :] + 0.5
    v = torch.arange(height, device=boxes.device, dtype=torch.float64)[None, :] + 0.5
    side_x = (b[:, 2] - b[:, 0]).clamp(min=1e-9)[:, None]
    side_y = (b[:, 3] - b[:, 1]).clamp(min=1e-9)[:, None]
    col = ((u - b[:, :1]) / side_x * w).floor().clamp(0, w - 1).long()  # (n, W)
    row = ((v - b[:, 1:2]) / side_y * h).floor().clamp(0, h - 1).long()  # (n, H)
    iu, iv = torch.arange(width, device=boxes.device), torch.arange(height, device=boxes.device)
    in_col = (iu[None, :] >= u0[:, None]) & (iu[None, :] < u1[:, None])  # (n, W): pixel ranges [u0, u1)
    in_row = (iv[None, :] >= v0[:, None]) & (iv[None, :] < v1[:, None])
    y = cells.shape[0]
    rows = cells.gather(2, row[None, :, :, None].expand(y, n, height, w))  # (Y, n, H, w)
    vals = rows.gather(3, col[None, :, None, :].expand(y, n, height, width))  # (Y, n, H, W)
    mask = (in_row[:, :, None] & in_col[:, None, :]).to(vals.dtype)  # (n, H, W)
    total = (vals * mask).sum(dim=1)
    return total / mask.sum(dim=0).clamp(min=1)


@dataclass(frozen=True)
class CellCueFusion:
    """A rank rule (``base``) sharpened by the per-cell feature distance of the matched parts."""

    base: BoxFusion  # a rank rule of rank_fusion (LoC on the rank scale, >= 1)
    weight: Weight = 1.0  # 0: the base rule; LoC_y[p] * (1 + weight * cue / max cue)

    def __post_init__(self) -> None:
        if not getattr(self.base, "uncovered_is_worst_rank", False):
            raise ValueError(f"cells fusion: base must be a rank rule, got {type(self.base).__name__}")
        if not self.weight >= 0:
            raise ValueError(f"cells fusion: weight must be >= 0, got {self.weight}")

    def cells(self, *args: Any, **kwargs: Any) -> Any:
        """The base rule's per-cell LoC (no cue: a caller without part features)."""
        return self.base.cells(*args, **kwargs)

    def __call__(self, *args: Any, **kwargs: Any) -> Tensor:
        return self.base(*args, **kwargs)

    def sharpen(self, loc: Tensor, cue: Tensor) -> Tensor:
        """(Y, H, W) base LoC and cue -> the sharpened (Y, H, W) LoC (the cue's max over all of it)."""
        top = cue.max()
        if not top > 0:
            return loc
        return (loc.to(torch.float64) * (1 + self.weight * cue.to(torch.float64) / top)).to(loc.dtype)
