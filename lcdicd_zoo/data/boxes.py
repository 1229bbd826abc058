"""The pixel-membership rule for boxes, shared by the summary, the oracle and the protocol.

Pixel (u, v) (integer column u, row v) belongs to box [x0, x1) x [y0, y1) (float pixels) when its
centre (u + 0.5, v + 0.5) lies inside. A box that holds no pixel centre gets the one pixel that
contains its centre, so every annotated object counts for at least one pixel.
"""

from __future__ import annotations

import torch


def box_pixel_ranges(xyxy: torch.Tensor, height: int, width: int) -> torch.Tensor:
    """(n, 4) float XYXY boxes -> (n, 4) long half-open pixel ranges ``[u0, v0, u1, v1)`` in the image."""
    xyxy = torch.as_tensor(xyxy, dtype=torch.float64).reshape(-1, 4)
    lo = torch.ceil(xyxy[:, :2] - 0.5)
    hi = torch.ceil(xyxy[:, 2:] - 0.5)
    size = torch.tensor([width, height], dtype=torch.float64)
    lo, hi = torch.minimum(lo.clamp(min=0), size), torch.minimum(hi.clamp(min=0), size)
    centre = torch.floor((xyxy[:, :2] + xyxy[:, 2:]) / 2).clamp(min=0)
    centre = torch.minimum(centre, size - 1)
    empty = hi <= lo  # per axis
    lo = torch.where(empty, centre, lo)
    hi = torch.where(empty, centre + 1, hi)
    return torch.cat([lo, hi], dim=1).long()


def boxes_mask(xyxy: torch.Tensor, height: int, width: int) -> torch.Tensor:
    """(H, W) bool: pixels inside at least one box (vectorised over boxes, no pixel loop)."""
    r = box_pixel_ranges(xyxy, height, width)
    if len(r) == 0:
        return torch.zeros(height, width, dtype=torch.bool)
    u = torch.arange(width)
    v = torch.arange(height)
    in_u = (u[None, :] >= r[:, 0:1]) & (u[None, :] < r[:, 2:3])  # (n, W)
    in_v = (v[None, :] >= r[:, 1:2]) & (v[None, :] < r[:, 3:4])  # (n, H)
    return (in_v.float().T @ in_u.float()) > 0  # (H, n) @ (n, W): any box covering the pixel
