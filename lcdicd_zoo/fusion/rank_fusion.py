"""Pixel-wise rank fusion in box space: (n, 4) query boxes, (Y, n) ranks -> (Y, H, W) LoC.

The rules are those of docs/architecture.md §6.5.

Every pixel statistic is a sum of per-box values over the boxes covering the pixel, so it is built
with a 2-D difference array (+v / -v at the four corners of each box's pixel range) and two cumulative
sums, on the coordinate-compressed grid of the box edges (at most (2n + 1)^2 cells, every pixel of a
cell is covered by the same boxes), then gathered to pixels once: O(Y * (n^2 + H * W)), no loop over
pixels, boxes or hypotheses. Accumulation is float64 (the +v / -v cancellations stay exact to ~1e-12),
the result the default dtype.

Pixel membership is the protocol's rule (:func:`lcdicd_zoo.data.boxes.box_pixel_ranges`): pixel (u, v)
is in box [x0, x1) x [y0, y1) iff its centre (u + 0.5, v + 0.5) is; a box holding no centre on an axis
takes the pixel of its centre on that axis.

Pixels covered by no box get ``worst_rank`` (the caller passes the rank-list length, the database's
``num_entries`` = M * n); with the full-image box, as every built-in proposal has, this cannot happen.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import torch
from torch import Tensor

from lcdicd_zoo.data.boxes import box_pixel_ranges


class BoxGrid(NamedTuple):
    """The coarsest grid whose cell edges include every box edge: each box is a block of cells.

    ``cells`` (n, 4) long box ranges in cell indices ``[c0, r0, c1, r1)``; ``pixel_cell`` (H, W) long
    the flat index ``row * cols + col`` of each pixel's cell; ``shape`` = (rows, cols) of cells.
    """

    cells: Tensor
    pixel_cell: Tensor
    shape: tuple[int, int]


def box_grid(ranges: Tensor, height: int, width: int) -> BoxGrid:
    """Coordinate-compress (n, 4) half-open pixel ranges ``[u0, v0, u1, v1)`` (<= 2n + 1 cells a side)."""
    r = ranges.to(torch.long)

    def axis(lo: Tensor, hi: Tensor, length: int) -> tuple[Tensor, Tensor, Tensor]:
        edges = torch.unique(torch.cat([lo, hi, torch.tensor([0, length], device=r.device)]))  # sorted
        pixel_cell = torch.searchsorted(edges, torch.arange(length, device=r.device), right=True) - 1
        return torch.searchsorted(edges, lo), torch.searchsorted(edges, hi), pixel_cell

    u0, v0, u1, v1 = (t.contiguous() for t in r.unbind(dim=1))
    c0, c1, col_cell = axis(u0, u1, width)
    r0, r1, row_cell = axis(v0, v1, height)
    rows, cols = int(row_cell[-1]) + 1 if height else 0, int(col_cell[-1]) + 1 if width else 0
    return BoxGrid(torch.stack([c0, r0, c1, r1], dim=1), row_cell[:, None] * cols + col_cell, (rows, cols))


def cell_sums(grid: BoxGrid, values: Tensor) -> Tensor:
    """``out[y, cell] = sum over boxes j covering the cell of values[y, j]``: (Y, n) -> (Y, rows, cols).

    A difference array (+v at the top-left and bottom-right corner, -v at the other two) and a cumulative
    sum over each axis; duplicate corners accumulate.
    """
    y = values.shape[0]
    rows, cols = grid.shape
    c0, r0, c1, r1 = grid.cells.to(values.device).unbind(dim=1)
    stride = cols + 1  # the difference array is (rows + 1, cols + 1): a box may end at the last cell
    corners = torch.cat([r0 * stride + c0, r0 * stride + c1, r1 * stride + c0, r1 * stride + c1])  # (4n,)
    signed = torch.cat([values, -values, -values, values], dim=1)  # (Y, 4n), matching ``corners``
    diff = torch.zeros(y, (rows + 1) * stride, dtype=values.dtype, device=values.device)
    diff.index_add_(1, corners, signed)
    return diff.view(y, rows + 1, stride).cumsum(dim=1).cumsum(dim=2)[:, :rows, :cols]


def to_pixels(grid: BoxGrid, cell_values: Tensor) -> Tensor:
    """(Y, rows, cols) per-cell values -> (Y, H, W) per-pixel values (one flat gather)."""
    y = cell_values.shape[0]
    index = grid.pixel_cell.to(cell_values.device)
    return cell_values.reshape(y, -1).index_select(1, index.flatten()).view(y, *index.shape)


def box_space_sum(ranges: Tensor, values: Tensor, height: int, width: int) -> Tensor:
    """``out[y, p] = sum over boxes j covering pixel p of values[y, j]``.

    ``ranges`` (n, 4) long half-open pixel ranges ``[u0, v0, u1, v1)``; ``values`` (Y, n). Returns
    (Y, H, W) in ``values``' dtype.
    """
    grid = box_grid(ranges, height, width)
    return to_pixels(grid, cell_sums(grid, values))


@lru_cache(maxsize=64)
def _query_grid(xyxy: tuple[float, ...], height: int, width: int, device: str) -> tuple[BoxGrid, Tensor]:
    """The grid and per-cell cover count |J| of one box set; every query of one size has the same boxes
    (fixed proposals), so this is built once. The cached tensors are only ever read."""
    b = torch.tensor(xyxy, dtype=torch.float64).reshape(-1, 4)
    # box_pixel_ranges reads COCO xywh; in float64, x0 + (x1 - x0) == x1 exactly for float32 inputs
    xywh = torch.cat([b[:, :2], b[:, 2:] - b[:, :2]], dim=1)
    grid = box_grid(box_pixel_ranges(xywh, height, width), height, width)
    grid = BoxGrid(grid.cells.to(device), grid.pixel_cell.to(device), grid.shape)
    count = cell_sums(grid, torch.ones(1, b.shape[0], dtype=torch.float64, device=device)).round()
    return grid, count  # count: (1, rows, cols)


def _fuse(boxes: Tensor, ranks: Tensor, height: int, width: int, worst_rank: float, harmonic: bool) -> Tensor:
    if ranks.ndim != 2 or boxes.reshape(-1, 4).shape[0] != ranks.shape[1]:
        raise ValueError(
            f"need boxes (n, 4) and ranks (Y, n); got {tuple(boxes.shape)}, {tuple(ranks.shape)}"
        )
    key = tuple(boxes.detach().reshape(-1).tolist())
    grid, count = _query_grid(key, int(height), int(width), str(ranks.device))
    r = ranks.to(torch.float64)
    if harmonic:
        loc = count / cell_sums(grid, r.reciprocal())
    else:
        loc = cell_sums(grid, r) / count
    worst = torch.as_tensor(float(worst_rank), dtype=loc.dtype, device=loc.device)
    loc = torch.where(count > 0, loc, worst).to(torch.get_default_dtype())
    return to_pixels(grid, loc)  # the only per-pixel work: one gather into (Y, H, W)


def harmonic_fusion(boxes: Tensor, ranks: Tensor, height: int, width: int, worst_rank: float) -> Tensor:
    """Paper eq. 1: ``LoC[p] = |J[p]| / sum_{j in J[p]} 1 / r_j`` (the harmonic mean of covering ranks)."""
    return _fuse(boxes, ranks, height, width, worst_rank, harmonic=True)


def arithmetic_fusion(boxes: Tensor, ranks: Tensor, height: int, width: int, worst_rank: float) -> Tensor:
    """``LoC[p] = sum_{j in J[p]} r_j / |J[p]|`` (the arithmetic mean of covering ranks)."""
    return _fuse(boxes, ranks, height, width, worst_rank, harmonic=False)


@dataclass(frozen=True)
class HarmonicFusion:
    """The paper's rule (eq. 1): the harmonic mean of the ranks of the boxes covering each pixel."""

    def __call__(self, boxes: Tensor, ranks: Tensor, height: int, width: int, *, worst_rank: float) -> Tensor:
        """(n, 4) XYXY query boxes, (Y, n) ranks -> (Y, H, W) LoC, higher = more likely changed."""
        return harmonic_fusion(boxes, ranks, height, width, worst_rank)


@dataclass(frozen=True)
class ArithmeticFusion:
    """The arithmetic mean of the covering ranks (an ablation: one bad rank weighs more than in eq. 1)."""

    def __call__(self, boxes: Tensor, ranks: Tensor, height: int, width: int, *, worst_rank: float) -> Tensor:
        """(n, 4) XYXY query boxes, (Y, n) ranks -> (Y, H, W) LoC, higher = more likely changed."""
        return arithmetic_fusion(boxes, ranks, height, width, worst_rank)
