"""Pixel-wise rank fusion in box space: (n, 4) query boxes, (Y, n) ranks -> (Y, H, W) LoC.

The rules and their orientation are those of docs/architecture.md §6.5: every rule's LoC is higher =
more likely changed, so the pooling's minimum over hypotheses keeps the best one.

Every pixel of a cell of the coordinate-compressed grid of the box edges (at most (2n + 1)^2 cells) is
covered by the same boxes, so each rule is computed per cell, (Y, rows, cols), and gathered to pixels
once (:meth:`BoxFusion.cells` gives the cells, so that the pooling can run on them first). Sums over
the covering boxes are built with a 2-D difference array (+v / -v at the four corners of each box's
cell range) and two cumulative sums: O(Y * (n + cells)). Order statistics (min, max, median) reduce a
(cells, n) coverage mask: O(Y * cells * n). No loop over pixels, boxes or hypotheses. Accumulation is
float64 (the +v / -v cancellations stay exact to ~1e-12), the result the default dtype.

Pixel membership is the protocol's rule (:func:`lcdicd_zoo.data.boxes.box_pixel_ranges`): pixel (u, v)
is in box [x0, x1) x [y0, y1) iff its centre (u + 0.5, v + 0.5) is; a box holding no centre on an axis
takes the pixel of its centre on that axis.

Pixels covered by no box get ``worst_rank`` under the rank rules and 0 (the fused score of no list)
under the score rules; the caller passes the rank-list length ``worst_rank``, the database's
``num_entries`` = M * n. With the full-image box, as every built-in proposal has, no pixel is uncovered.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import torch
from torch import Tensor

from lcdicd_zoo.data.boxes import box_pixel_ranges
from lcdicd_zoo.markers import Weight


class BoxGrid(NamedTuple):
    """The coarsest grid whose cell edges include every box edge: each box is a block of cells.

    ``cells`` (n, 4) long box ranges in cell indices ``[c0, r0, c1, r1)``; ``row_cell`` (H,) and
    ``col_cell`` (W,) long the cell row of each pixel row and the cell column of each pixel column;
    ``shape`` = (rows, cols) of cells. The difference array of :func:`cell_sums`: ``corners`` (m,) long
    flat cell indices of the box corners inside the grid (top-left, top-right, bottom-left,
    bottom-right of every box, in that order, those beyond the last row or column left out: they
    touch no cell), ``corner_box`` (m,) long their boxes, ``corner_sign`` (m,) int8 +1 / -1.
    """

    cells: Tensor
    row_cell: Tensor
    col_cell: Tensor
    shape: tuple[int, int]
    corners: Tensor
    corner_box: Tensor
    corner_sign: Tensor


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
    corner_row, corner_col = torch.cat([r0, r0, r1, r1]), torch.cat([c0, c1, c0, c1])
    n = r.shape[0]
    sign = torch.tensor([1, -1, -1, 1], dtype=torch.int8, device=r.device).repeat_interleave(n)
    inside = (corner_row < rows) & (corner_col < cols)
    box = torch.arange(n, device=r.device).repeat(4)
    return BoxGrid(
        torch.stack([c0, r0, c1, r1], dim=1),
        row_cell,
        col_cell,
        (rows, cols),
        (corner_row * cols + corner_col)[inside],
        box[inside],
        sign[inside],
    )


def cell_sums(grid: BoxGrid, values: Tensor) -> Tensor:
    """``out[y, cell] = sum over boxes j covering the cell of values[y, j]``: (Y, n) -> (Y, rows, cols).

    A difference array (+v at the top-left and bottom-right corner, -v at the other two) and a cumulative
    sum over each axis; duplicate corners accumulate. ``grid`` and ``values`` share a device.
    """
    signed = values.index_select(1, grid.corner_box).mul_(grid.corner_sign)  # (Y, m), exact: v or -v
    diff = torch.zeros(
        values.shape[0], grid.shape[0] * grid.shape[1], dtype=values.dtype, device=values.device
    )
    return diff.index_add_(1, grid.corners, signed).view(-1, *grid.shape).cumsum(dim=1).cumsum(dim=2)


def to_pixels(grid: BoxGrid, cell_values: Tensor) -> Tensor:
    """(..., rows, cols) per-cell values -> (..., H, W) per-pixel values: the cell columns, then the
    rows, gathered (two copies; a flat per-pixel index would read H * W indices)."""
    return cell_values.index_select(-1, grid.col_cell).index_select(-2, grid.row_cell)  # (.., rows, W) first


def box_space_sum(ranges: Tensor, values: Tensor, height: int, width: int) -> Tensor:
    """``out[y, p] = sum over boxes j covering pixel p of values[y, j]``.

    ``ranges`` (n, 4) long half-open pixel ranges ``[u0, v0, u1, v1)``; ``values`` (Y, n). Returns
    (Y, H, W) in ``values``' dtype.
    """
    grid = box_grid(ranges.to(values.device), height, width)
    return to_pixels(grid, cell_sums(grid, values))


class QueryGrid(NamedTuple):
    """One box set's grid; per cell its cover count ``count`` (1, rows, cols) float64 and ``covered``
    (count > 0; ``all_covered``: everywhere); ``cover`` (rows * cols, n) bool: cell ``row * cols + col``
    lies in box ``j``."""

    grid: BoxGrid
    count: Tensor
    all_covered: bool
    covered: Tensor
    cover: Tensor


@lru_cache(maxsize=64)
def _query_grid(xyxy: tuple[float, ...], height: int, width: int, device: str) -> QueryGrid:
    """The grid, cover counts and coverage mask of one box set; every query of one size has the same
    boxes (fixed proposals), so this is built once. The cached tensors are only ever read."""
    b = torch.tensor(xyxy, dtype=torch.float64).reshape(-1, 4)
    # box_pixel_ranges reads COCO xywh; in float64, x0 + (x1 - x0) == x1 exactly for float32 inputs
    xywh = torch.cat([b[:, :2], b[:, 2:] - b[:, :2]], dim=1)
    grid = box_grid(box_pixel_ranges(xywh, height, width), height, width)
    grid = BoxGrid(*(t.to(device) if isinstance(t, Tensor) else t for t in grid))
    count = cell_sums(grid, torch.ones(1, b.shape[0], dtype=torch.float64, device=device)).round()
    rows, cols = grid.shape
    c0, r0, c1, r1 = grid.cells.unbind(dim=1)
    row = torch.arange(rows, device=device)[:, None]
    col = torch.arange(cols, device=device)[:, None]
    in_rows, in_cols = (row >= r0) & (row < r1), (col >= c0) & (col < c1)  # (rows, n), (cols, n)
    cover = (in_rows[:, None, :] & in_cols[None, :, :]).reshape(rows * cols, -1)
    return QueryGrid(grid, count, bool((count > 0).all()), count > 0, cover)


def _check(boxes: Tensor, ranks: Tensor) -> None:
    if ranks.ndim != 2 or boxes.numel() != 4 * ranks.shape[1]:
        raise ValueError(
            f"need boxes (n, 4) and ranks (Y, n); got {tuple(boxes.shape)}, {tuple(ranks.shape)}"
        )


def _masked(q: QueryGrid, r: Tensor, fill: float) -> Tensor:
    """(Y, n) ranks -> (Y, rows * cols, n): each cell's covering ranks, ``fill`` for the other boxes."""
    return torch.where(q.cover, r[:, None, :], torch.tensor(fill, dtype=r.dtype, device=r.device))


def _cells(q: QueryGrid, flat: Tensor) -> Tensor:
    """(Y, rows * cols) -> (Y, rows, cols)."""
    return flat.view(flat.shape[0], *q.grid.shape)


class BoxFusion:
    """A rank-fusion rule: :meth:`cell_loc` per cell of the box grid; :meth:`cells` and ``__call__``
    add the checks, the uncovered cells and the gather to pixels."""

    #: LoC of a pixel no box covers: the worst rank (rank rules) or 0, the fused score of no list
    uncovered_is_worst_rank = True

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        """(Y, n) float64 ranks -> (Y, rows, cols) float64 LoC of the covered cells (others: anything)."""
        raise NotImplementedError

    def cells(
        self, boxes: Tensor, ranks: Tensor, height: int, width: int, *, worst_rank: float
    ) -> tuple[BoxGrid, Tensor]:
        """(n, 4) XYXY query boxes, (Y, n) ranks -> the query's grid and (Y, rows, cols) LoC per cell, in
        the default dtype; :func:`to_pixels` of the two is ``__call__``'s (Y, H, W)."""
        _check(boxes, ranks)
        key = tuple(boxes.reshape(-1).tolist())
        q = _query_grid(key, int(height), int(width), str(ranks.device))
        loc = self.cell_loc(q, ranks.to(torch.float64), float(worst_rank))
        if not q.all_covered:  # never with the full-image box
            empty = float(worst_rank) if self.uncovered_is_worst_rank else 0.0
            loc = torch.where(q.covered, loc, empty)
        return q.grid, loc.to(torch.get_default_dtype())

    def __call__(self, boxes: Tensor, ranks: Tensor, height: int, width: int, *, worst_rank: float) -> Tensor:
        """(n, 4) XYXY query boxes, (Y, n) ranks -> (Y, H, W) LoC, higher = more likely changed."""
        grid, loc = self.cells(boxes, ranks, height, width, worst_rank=worst_rank)
        return to_pixels(grid, loc)  # the only per-pixel work: one gather into (Y, H, W)


# Rank rules: LoC on the rank scale, a mean or an order statistic of the covering ranks r_j, j in J[p].


@dataclass(frozen=True)
class HarmonicFusion(BoxFusion):
    """The paper's rule (eq. 1): the harmonic mean of the ranks of the boxes covering each pixel."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return q.count / cell_sums(q.grid, ranks.reciprocal())


@dataclass(frozen=True)
class ArithmeticFusion(BoxFusion):
    """The arithmetic mean of the covering ranks (an ablation: one bad rank weighs more than in eq. 1)."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return cell_sums(q.grid, ranks) / q.count


@dataclass(frozen=True)
class GeometricFusion(BoxFusion):
    """The geometric mean of the covering ranks, ``exp(mean log r)``: between eq. 1 and the arithmetic."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return torch.exp(cell_sums(q.grid, ranks.log()) / q.count)


@dataclass(frozen=True)
class MinFusion(BoxFusion):
    """The lowest covering rank: a pixel is as unchanged as its best-matching box says."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return _cells(q, _masked(q, ranks, math.inf).amin(dim=2))


@dataclass(frozen=True)
class MaxFusion(BoxFusion):
    """The highest covering rank: a pixel is as changed as its worst-matching box says."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return _cells(q, _masked(q, ranks, -math.inf).amax(dim=2))


@dataclass(frozen=True)
class MedianFusion(BoxFusion):
    """The median of the covering ranks (the mean of the two middle ones for an even count)."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        ordered = _masked(q, ranks, math.inf).sort(dim=2).values  # covering ranks first, ascending
        c = q.count.reshape(1, -1, 1).to(torch.long).expand(ranks.shape[0], -1, 1)
        lo = ordered.gather(2, ((c - 1) // 2).clamp(min=0))  # an uncovered cell reads an inf, replaced
        hi = ordered.gather(2, (c // 2).clamp(max=ordered.shape[2] - 1))
        return _cells(q, ((lo + hi) / 2).squeeze(2))


# Score rules: each box gives a score s_j, higher = better match; the fused score F[p] is a sum over
# J[p], and LoC = -F[p] (higher = more likely changed; the minimum over hypotheses = the highest F).


def minmax_scores(ranks: Tensor, worst_rank: float) -> Tensor:
    """Ranks min-max normalised to scores: ``(N - r) / (N - 1)``, 1 for rank 1, 0 for the worst rank
    ``N`` (1 when ``N = 1``: the only entry is the best)."""
    if worst_rank <= 1:
        return torch.ones_like(ranks)
    return (worst_rank - ranks) / (worst_rank - 1)


class ScoreFusion(BoxFusion):
    """A score rule: LoC = -(fused score); a pixel no box covers has score 0 (LoC 0)."""

    uncovered_is_worst_rank = False


@dataclass(frozen=True)
class RRFFusion(ScoreFusion):
    """Reciprocal rank fusion (Cormack et al. 2009): ``LoC = -sum_j 1 / (k + r_j)``."""

    k: Weight = 60.0  # rank offset: larger k flattens the gap between rank 1 and lower ranks

    def __post_init__(self) -> None:
        if not self.k >= 0:
            raise ValueError(f"rrf: k must be >= 0, got {self.k}")

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return -cell_sums(q.grid, (self.k + ranks).reciprocal())


@dataclass(frozen=True)
class ISRFusion(ScoreFusion):
    """Inverse square rank (Mourão et al.): ``LoC = -|J| * sum_j 1 / r_j^2``."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return -(q.count * cell_sums(q.grid, ranks.square().reciprocal()))


@dataclass(frozen=True)
class BordaFusion(ScoreFusion):
    """Borda count: rank r of N entries earns ``N - r + 1`` points; ``LoC = -sum_j (N - r_j + 1)``."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return -cell_sums(q.grid, worst_rank - ranks + 1)


@dataclass(frozen=True)
class CombSUMFusion(ScoreFusion):
    """CombSUM (Fox & Shaw) of min-max normalised ranks: ``LoC = -sum_j (N - r_j) / (N - 1)``."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return -cell_sums(q.grid, minmax_scores(ranks, worst_rank))


@dataclass(frozen=True)
class CombMNZFusion(ScoreFusion):
    """CombMNZ: CombSUM times the number of covering boxes, ``LoC = -|J| * sum_j (N - r_j) / (N - 1)``."""

    def cell_loc(self, q: QueryGrid, ranks: Tensor, worst_rank: float) -> Tensor:
        return -(q.count * cell_sums(q.grid, minmax_scores(ranks, worst_rank)))


def harmonic_fusion(boxes: Tensor, ranks: Tensor, height: int, width: int, worst_rank: float) -> Tensor:
    """Paper eq. 1: ``LoC[p] = |J[p]| / sum_{j in J[p]} 1 / r_j`` (the harmonic mean of covering ranks)."""
    return HarmonicFusion()(boxes, ranks, height, width, worst_rank=worst_rank)


def arithmetic_fusion(boxes: Tensor, ranks: Tensor, height: int, width: int, worst_rank: float) -> Tensor:
    """``LoC[p] = sum_{j in J[p]} r_j / |J[p]|`` (the arithmetic mean of covering ranks)."""
    return ArithmeticFusion()(boxes, ranks, height, width, worst_rank=worst_rank)
