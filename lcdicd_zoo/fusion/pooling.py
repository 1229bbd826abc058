"""Pooling of the Y hypotheses' LoC: (Y, ...) -> (...) (docs/architecture.md §6.6).

One interface for every pooling, ``pooling(loc, scores)``: ``loc`` (Y, H, W) maps, or (Y, rows, cols)
cells of the query's box grid (every hypothesis shares the query's boxes, so LCD-ICD pools the cells
and gathers once, :func:`fuse_and_pool`); ``scores`` (Y,) the hypotheses' NBNN distances (lower =
better, ``Found.hypothesis_scores``), or None where there are none (the GT-viewpoint setting: one map).
Every pooling is element-wise over the trailing dimensions, so pooling cells then gathering equals
gathering then pooling, bit for bit. Sums over hypotheses are therefore sequential float64 sums
(``cumsum``): torch's float32 ``sum`` / ``mean`` over dim 0 picks its summation order by the tensor's
shape, so (Y, rows, cols) and (Y, H, W) would round differently.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch
from torch import Tensor

from lcdicd_zoo.fusion.rank_fusion import to_pixels
from lcdicd_zoo.markers import Positive


def _check(loc: Tensor, scores: Tensor | None) -> Tensor:
    if loc.ndim != 3 or loc.shape[0] == 0:
        raise ValueError(f"need (Y, H, W) LoC maps with Y >= 1, got shape {tuple(loc.shape)}")
    if scores is not None and tuple(scores.shape) != (loc.shape[0],):
        raise ValueError(f"need (Y,) scores for {loc.shape[0]} maps, got shape {tuple(scores.shape)}")
    return loc


def _sum(loc: Tensor) -> Tensor:
    """The sum over dim 0 in the order y = 0, 1, ... whatever the shape (a scan is sequential)."""
    return loc.cumsum(dim=0)[-1]


def _scores(loc: Tensor, scores: Tensor | None, who: str) -> Tensor:
    """The scores a score-reading pooling needs; a single map needs none (its weight is 1)."""
    if scores is None:
        if loc.shape[0] == 1:
            return torch.zeros(1, dtype=torch.float64, device=loc.device)
        raise ValueError(f"{who} pooling needs the hypotheses' NBNN scores for {loc.shape[0]} maps")
    return scores.to(device=loc.device, dtype=torch.float64)


@dataclass(frozen=True)
class MinPooling:
    """The paper's minimum: a wrong hypothesis raises LoC everywhere, so each pixel keeps its lowest."""

    def __call__(self, loc: Tensor, scores: Tensor | None = None) -> Tensor:
        return _check(loc, scores).amin(dim=0)


@dataclass(frozen=True)
class MeanPooling:
    """The mean over hypotheses (an ablation: wrong hypotheses are not filtered out)."""

    def __call__(self, loc: Tensor, scores: Tensor | None = None) -> Tensor:
        return (_sum(_check(loc, scores).to(torch.float64)) / loc.shape[0]).to(loc.dtype)


@dataclass(frozen=True)
class ScoreWeightedPooling:
    """A weighted mean, weights ``softmax_h(-S_h / temperature)`` of the NBNN distances ``S_h``."""

    temperature: Positive = 0.1  # in NBNN distance units: -> 0 gives top1, -> inf gives mean

    def __post_init__(self) -> None:
        if not self.temperature > 0:
            raise ValueError(f"score_weighted: temperature must be > 0, got {self.temperature}")

    def __call__(self, loc: Tensor, scores: Tensor | None = None) -> Tensor:
        s = _scores(_check(loc, scores), scores, "score_weighted")
        weights = torch.softmax(-s / self.temperature, dim=0)  # softmax subtracts the max: no overflow
        return _sum(weights.view(-1, 1, 1) * loc.to(torch.float64)).to(loc.dtype)


@dataclass(frozen=True)
class Top1Pooling:
    """The map of the best-scored hypothesis (lowest NBNN distance; the first of equal ones)."""

    def __call__(self, loc: Tensor, scores: Tensor | None = None) -> Tensor:
        s = _scores(_check(loc, scores), scores, "top1")
        return loc[int(torch.argmin(s))]  # argmin returns the first minimum


def fuse_and_pool(
    fusion: Any,
    pooling: Any,
    boxes: Tensor,
    ranks: Tensor,
    height: int,
    width: int,
    *,
    worst_rank: float,
    scores: Tensor | None,
) -> Tensor:
    """LCD-ICD's (H, W) LoC map: ``fusion.cells`` (Y, rows, cols), pooled over Y on the cells, then one
    gather to pixels. Equals ``pooling(fusion(...), scores)`` of the (Y, H, W) maps; the per-pixel work
    is one (H, W) gather instead of Y of them plus a pooling over Y * H * W values."""
    grid, cells = fusion.cells(boxes, ranks, height, width, worst_rank=worst_rank)
    return to_pixels(grid, pooling(cells, scores))


def fuse_and_pool_each(
    fusion: Any,
    pooling: Any,
    boxes: list[Tensor],
    ranks: list[Tensor],
    height: int,
    width: int,
    *,
    worst_rank: float,
    scores: Tensor | None,
) -> Tensor:
    """The per-hypothesis path: hypothesis ``h`` has its own (n_h, 4) boxes and (n_h,) ranks (e.g. the
    query's plus its reference-side parts), so each is fused on its own grid, gathered to (H, W), and the
    (Y, H, W) maps are pooled. With every hypothesis given the same boxes it equals
    :func:`fuse_and_pool` bit for bit (each rule is row-wise in Y, each pooling element-wise)."""
    if len(boxes) != len(ranks) or not boxes:
        raise ValueError(f"need one box set per hypothesis's ranks, got {len(boxes)} and {len(ranks)}")
    maps = [  # one hypothesis at a time: their grids differ
        fusion(b, r.reshape(1, -1), height, width, worst_rank=worst_rank)[0]
        for b, r in zip(boxes, ranks, strict=True)
    ]
    return pooling(torch.stack(maps), scores)
