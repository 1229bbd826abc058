"""AUPRO: the normalised area under the per-region overlap curve up to a false-positive rate (anomalib's).

Regions are the connected components (8-connected) of each query's ground-truth union
(:mod:`.regions`). At a threshold t (predict changed iff LoC >= t):

- PRO(t) = the mean over all regions of all queries of (region pixels predicted) / (region pixels);
- FPR(t) = (negative pixels predicted) / (negative pixels), over every negative pixel of every query.

The curve (FPR, PRO) over the thresholds is integrated by the trapezoid rule from FPR = 0 to
``fpr_limit`` (its end interpolated linearly at the limit) and divided by ``fpr_limit``, so a
perfect map scores 1 and a random one about ``fpr_limit / 2``. Thresholds are the bin edges of
:mod:`.thresholds` (b = B .. 0, from "nothing predicted", the point (0, 0), to "everything", (1, 1)).
Memory: one histogram of ``num_bins`` per region, one for the negatives.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.data.masks import components
from lcdicd_zoo.evaluation.metrics.thresholds import ScoreRange


def partial_auc(fpr: np.ndarray, pro: np.ndarray, limit: float) -> float:
    """Trapezoid area under (fpr, pro) (fpr ascending, starting at 0) up to ``limit``, over ``limit``."""
    keep = fpr <= limit
    x, y = fpr[keep], pro[keep]
    if keep.sum() < fpr.size:  # interpolate the curve at the limit
        i = int(np.argmax(~keep))  # the first point past the limit
        x0, x1, y0, y1 = fpr[i - 1], fpr[i], pro[i - 1], pro[i]
        y_lim = y0 + (y1 - y0) * (limit - x0) / (x1 - x0)
        x, y = np.append(x, limit), np.append(y, y_lim)
    return float(np.sum((x[1:] - x[:-1]) * (y[1:] + y[:-1]) / 2) / limit)


@dataclass(frozen=True)
class AUPROResult:
    aupro: float
    fpr_limit: float
    n_regions: int
    num_bins: int

    def summary(self) -> dict[str, Any]:
        return {
            "aupro": self.aupro,
            "fpr_limit": self.fpr_limit,
            "n_regions": self.n_regions,
            "num_bins": self.num_bins,
            "rule": "8-connected regions of the GT union; PRO = mean region overlap, FPR over all "
            "negative pixels; trapezoid up to fpr_limit, divided by it",
        }


class AUPROAccumulator:
    def __init__(self, score_range: ScoreRange, num_bins: int = 1000, fpr_limit: float = 0.3) -> None:
        if not 0 < fpr_limit <= 1:
            raise ValueError(f"fpr_limit must be in (0, 1], got {fpr_limit}")
        self.range, self.num_bins, self.fpr_limit = score_range, int(num_bins), float(fpr_limit)
        self._regions: list[Tensor] = []  # (n_q, B) per-region histograms
        self._neg = torch.zeros(self.num_bins, dtype=torch.int64)

    def add(self, loc: Tensor, truth: Tensor) -> None:
        """One query: its LoC map (H, W) and ground-truth union (H, W) bool."""
        bins = self.range.bins(loc, self.num_bins)
        self.add_binned(bins, truth, torch.bincount(bins[~truth], minlength=self.num_bins))

    def add_binned(self, bins: Tensor, truth: Tensor, negatives: Tensor) -> None:
        """One query from its scores' bins, its truth and its histogram of negatives per bin."""
        self._neg += negatives
        n, labels, _ = components(truth.numpy(), connectivity=8)
        if n:
            inside = truth.flatten()
            lab = torch.from_numpy(labels).flatten()[inside].long()
            idx = (lab - 1) * self.num_bins + bins.flatten()[inside]
            self._regions.append(torch.bincount(idx, minlength=n * self.num_bins).reshape(n, self.num_bins))

    def result(self) -> AUPROResult:
        n_neg = int(self._neg.sum())
        n_regions = sum(r.shape[0] for r in self._regions)
        if not n_regions or n_neg == 0:
            return AUPROResult(float("nan"), self.fpr_limit, n_regions, self.num_bins)
        regions = torch.cat(self._regions).to(torch.float64)  # (R, B)
        # column j: predicted for bins >= B - 1 - j, i.e. thresholds b = B - 1 .. 0; b = B first (0, 0)
        above = regions.flip(1).cumsum(1) / regions.sum(1, keepdim=True)
        pro = torch.cat([torch.zeros(1, dtype=torch.float64), above.mean(0)])
        neg_above = self._neg.flip(0).cumsum(0).to(torch.float64)
        fpr = torch.cat([torch.zeros(1, dtype=torch.float64), neg_above / n_neg])
        aupro = partial_auc(fpr.numpy(), pro.numpy(), self.fpr_limit)
        return AUPROResult(aupro, self.fpr_limit, n_regions, self.num_bins)
