"""Pixel AUROC and AP of LoC maps against box masks (beyond the paper), in bounded memory.

- Labels: a pixel is positive iff it belongs to any annotated box of its query (pixel membership
  as in :mod:`..protocol.boxes`), or, in the engine, to the region of any annotation (its segmentation where
  it has one, :mod:`.regions`); all other pixels of the evaluated queries are negative.
- Normalisation (label-free): scores are binned into ``num_bins`` equal-width bins over
  [lo, hi] = the global min and max LoC of all evaluated maps, found in a first pass that reads no
  labels (or given by the caller). AUROC and AP depend only on the order of scores, so the LoC
  scale of a method does not matter; the only approximation is that pixels in one bin become ties.
- From the per-bin positive / negative counts, AUROC is the Mann-Whitney statistic with ties counted
  1/2, and AP is sklearn's step-wise ``sum_b (R_b - R_{b+1}) P_b`` with one threshold per bin; both
  equal sklearn's exact values whenever no two distinct scores share a bin.
- ``auroc_bin_bound`` = 1/2 * (positive-negative pixel pairs sharing a bin) / (P * N): the exact
  AUROC of the unbinned scores lies within this of the reported one.
- Memory: two int64 histograms of ``num_bins``; each map is binned and dropped.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import torch
from torch import Tensor

from lcdicd_zoo.data.boxes import box_mask
from lcdicd_zoo.evaluation.inputs import (
    ProtocolInputError,
    as_boxes,
    as_loc_map,
    check_query_sets,
    lookup_size,
)

NUM_BINS = 65536


@dataclass(frozen=True)
class PixelMetrics:
    """Pixel AUROC and AP (NaN when there are no positive or no negative pixels) and their binning."""

    auroc: float
    ap: float
    n_pos: int
    n_neg: int
    num_bins: int
    score_range: tuple[float, float]
    auroc_bin_bound: float

    def summary(self) -> dict[str, object]:
        return {
            "auroc": self.auroc,
            "ap": self.ap,
            "n_pos": self.n_pos,
            "n_neg": self.n_neg,
            "num_bins": self.num_bins,
            "score_range": list(self.score_range),
            "auroc_bin_bound": self.auroc_bin_bound,
            "rule": "equal-width bins over the global LoC [min, max] of the evaluated maps (label-free)",
        }


def histogram_metrics(pos: Tensor, neg: Tensor) -> tuple[float, float, float]:
    """(AUROC, AP, AUROC bin bound) from per-bin positive / negative counts (bins in ascending score)."""
    pos, neg = pos.to(torch.float64), neg.to(torch.float64)
    n_pos, n_neg = float(pos.sum()), float(neg.sum())
    if n_pos == 0 or n_neg == 0:
        return float("nan"), float("nan"), float("nan")
    pos_above = pos.flip(0).cumsum(0).flip(0) - pos  # positives in strictly higher bins
    auroc = float((neg * (pos_above + 0.5 * pos)).sum()) / (n_pos * n_neg)
    bound = 0.5 * float((pos * neg).sum()) / (n_pos * n_neg)
    tp = pos.flip(0).cumsum(0).flip(0)  # predicting "changed" for this bin and every higher one
    fp = neg.flip(0).cumsum(0).flip(0)
    precision = torch.where(tp + fp > 0, tp / (tp + fp).clamp(min=1), torch.zeros_like(tp))
    ap = float((pos * precision).sum()) / n_pos
    return auroc, ap, bound


class PixelHistogram:
    """Accumulates per-bin positive / negative pixel counts over queries for fixed bins on [lo, hi].

    Maps are validated by the caller (the engine, or :func:`evaluate_pixels`) with
    :func:`~lcdicd_zoo.evaluation.inputs.as_loc_map`; boxes are checked here."""

    def __init__(self, lo: float, hi: float, num_bins: int = NUM_BINS) -> None:
        if not (1 <= num_bins <= 2**23 and lo <= hi and torch.isfinite(torch.tensor([lo, hi])).all()):
            raise ProtocolInputError(
                f"pixel metrics need finite lo <= hi and 1 <= num_bins <= 2^23, got {lo}, {hi}, {num_bins}"
            )
        self.lo, self.hi, self.num_bins = float(lo), float(hi), int(num_bins)
        self.counts = torch.zeros(2 * self.num_bins, dtype=torch.int64)  # index 2 * bin + label

    def _scaled(self, loc: Tensor) -> Tensor:
        # floor((s - lo) * B / (hi - lo)) clamped to [0, B - 1], in the map's dtype and in place after
        # one allocation (fresh large buffers, not arithmetic, dominate the cost per pixel).
        scale = self.num_bins / (self.hi - self.lo) if self.hi > self.lo else 0.0
        return loc.sub(self.lo).mul_(scale).clamp_(0, self.num_bins - 1).floor_()

    def bins(self, loc: Tensor) -> Tensor:
        """Bin index (int32) ``floor((s - lo) * B / (hi - lo))`` of each score, computed in the map's
        dtype (monotone in s, so binning only merges neighbours, never reorders); scores outside
        [lo, hi] go to the first / last bin."""
        return self._scaled(loc).to(torch.int32)

    def add(self, query_id: int, loc: Tensor, boxes: Tensor, mask: Tensor | None = None) -> None:
        """Add one query's LoC map, validated by the caller (the engine), with its boxes; ``mask``
        (H, W) bool replaces the boxes' pixels as the positives (the regions of :mod:`.regions`)."""
        height, width = loc.shape
        if mask is None:
            mask = box_mask(as_boxes(query_id, boxes, height, width), height, width)
        # 2 * bin + label, still in floating point: exact since 2 * num_bins < 2^24.
        idx = self._scaled(loc).mul_(2).add_(mask).to(torch.int32).flatten()
        self.counts += torch.bincount(idx, minlength=2 * self.num_bins)

    def result(self) -> PixelMetrics:
        neg, pos = self.counts[0::2], self.counts[1::2]
        auroc, ap, bound = histogram_metrics(pos, neg)
        return PixelMetrics(
            auroc, ap, int(pos.sum()), int(neg.sum()), self.num_bins, (self.lo, self.hi), bound
        )


def score_range(
    loc_maps: Iterable[tuple[int, Tensor]], sizes: Mapping[int, tuple[int, int]] | None = None
) -> tuple[float, float]:
    """Global (min, max) LoC over ``(query id, map)`` pairs (the label-free first pass), maps validated."""
    lo, hi = float("inf"), float("-inf")
    for qid, loc in loc_maps:
        m = as_loc_map(qid, loc, lookup_size(sizes, qid))
        a, b = torch.aminmax(m)
        lo, hi = min(lo, float(a)), max(hi, float(b))
    if lo > hi:
        raise ProtocolInputError("no queries to evaluate: no LoC maps given")
    return lo, hi


def evaluate_pixels(
    loc_maps: Mapping[int, Tensor],
    boxes: Mapping[int, Tensor],
    *,
    sizes: Mapping[int, tuple[int, int]] | None = None,
    num_bins: int = NUM_BINS,
    range_: tuple[float, float] | None = None,
) -> PixelMetrics:
    """Pixel AUROC / AP of LoC maps (query id -> (H, W)) against their boxes (query id -> (n, 4) xywh).

    Without ``range_`` the maps are read twice (global min / max, then histograms), one at a time in
    id order, so a lazy Mapping keeps memory bounded. Every map read is validated
    (:func:`~.inputs.as_loc_map`, with the shape check when ``sizes`` is given).
    """
    qids = check_query_sets(loc_maps.keys(), boxes.keys())
    lo, hi = range_ if range_ is not None else score_range(((q, loc_maps[q]) for q in qids), sizes)
    hist = PixelHistogram(lo, hi, num_bins)
    for qid in qids:
        hist.add(qid, as_loc_map(qid, loc_maps[qid], lookup_size(sizes, qid)), boxes[qid])
    return hist.result()
