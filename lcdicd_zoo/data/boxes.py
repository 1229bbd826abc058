"""Which pixels a box holds: the one membership rule of the protocol, the summary and the oracle.

Pixel membership (the one rule used everywhere in the protocol, pixel metrics included): pixel
(u, v) -- integer column u, row v, covering [u, u+1) x [v, v+1) -- belongs to box ``[x, y, w, h]``
iff its centre (u + 0.5, v + 0.5) lies in the half-open [x, x + w) x [y, y + h), clipped to the
image. So a box holds the columns ``u0 = ceil(x - 0.5) <= u < u1 = ceil(x + w - 0.5)`` and rows
likewise. On an axis where that range is empty (a box thinner than a pixel between two centres), the
box takes the one pixel containing its centre on that axis (``floor(x + w / 2)``, clipped), so a box
containing no pixel centre gets the single pixel containing its centre and ``area(B) >= 1`` always.
``area(B)`` is the number of pixels of B, not ``w * h``.
"""

from __future__ import annotations

import torch
from torch import Tensor


def box_pixel_ranges(boxes: Tensor, height: int, width: int) -> Tensor:
    """Half-open pixel ranges ``(u0, v0, u1, v1)`` (int64, (n, 4)) of COCO boxes under the module's rule."""
    b = boxes.to(torch.float64).reshape(-1, 4)
    x, y, w, h = b.unbind(1)

    def axis(start: Tensor, size: Tensor, length: int) -> tuple[Tensor, Tensor]:
        lo = torch.ceil(start - 0.5).clamp(0, length)
        hi = torch.ceil(start + size - 0.5).clamp(0, length)
        centre = torch.floor(start + size / 2).clamp(0, length - 1)
        empty = hi <= lo
        return torch.where(empty, centre, lo).long(), torch.where(empty, centre + 1, hi).long()

    u0, u1 = axis(x, w, width)
    v0, v1 = axis(y, h, height)
    return torch.stack([u0, v0, u1, v1], dim=1)


def box_mask(boxes: Tensor, height: int, width: int) -> Tensor:
    """Bool (H, W): pixels inside any of the (n, 4) xywh boxes.

    Vectorised over boxes: the union is ``rows_in^T @ cols_in > 0`` for the (n, H) / (n, W) range
    indicators of the boxes (a small matrix product, exact in float32 for n < 2^24).
    """
    ranges = box_pixel_ranges(boxes, height, width)
    u0, v0, u1, v1 = (t[:, None] for t in ranges.unbind(1))
    rows = torch.arange(height)[None, :]
    cols = torch.arange(width)[None, :]
    rows_in = ((rows >= v0) & (rows < v1)).float()
    cols_in = ((cols >= u0) & (cols < u1)).float()
    return (rows_in.T @ cols_in) > 0
