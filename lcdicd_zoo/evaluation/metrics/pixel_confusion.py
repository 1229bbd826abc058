"""Pixel precision / recall / F1 / IoU of thresholded LoC maps, in the field's two conventions.

A pixel is positive when it lies in its query's ground-truth union (:mod:`.regions`); predicted
changed when ``LoC >= t``. With TP, FP, FN counted over pixels:

- P = TP / (TP + FP), R = TP / (TP + FN), F1 = 2 TP / (2 TP + FP + FN), IoU = TP / (TP + FP + FN).
- **global** (open-cd, torchange): one confusion matrix over every pixel of every evaluated query;
  a 0/0 ratio is 0 (scikit-learn's ``zero_division=0``).
- **per-image mean** (C-3PO): the ratios of each query, then their mean over the queries; a 0/0
  ratio is 0, as C-3PO's epsilon makes it (so a query without change scores F1 = 0 whatever is
  predicted, and one with change but no prediction too).
- At the fixed threshold ``t = lo + tau (hi - lo)`` (:mod:`.thresholds`), exactly; and **F1max**: the
  best F1 over the bin-edge thresholds, one threshold for the whole dataset in both conventions
  (per-image: the threshold that maximises the mean of the per-image F1s).

Memory: per query, the TP / FP / FN at t and two int64 histograms of ``num_bins`` bins.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch
from torch import Tensor

from lcdicd_zoo.evaluation.metrics.thresholds import ScoreRange


def ratios(tp: Tensor, fp: Tensor, fn: Tensor) -> dict[str, Tensor]:
    """P, R, F1, IoU (float64, elementwise) with 0/0 = 0."""
    tp, fp, fn = (x.to(torch.float64) for x in (tp, fp, fn))

    def div(a: Tensor, b: Tensor) -> Tensor:
        return torch.where(b > 0, a / b.clamp(min=1), torch.zeros_like(a))

    return {
        "precision": div(tp, tp + fp),
        "recall": div(tp, tp + fn),
        "f1": div(2 * tp, 2 * tp + fp + fn),
        "iou": div(tp, tp + fp + fn),
    }


@dataclass(frozen=True)
class ConfusionResult:
    """Both conventions at the fixed threshold, and F1max in both (fractions in [0, 1])."""

    tau: float
    threshold: float
    global_: dict[str, float]
    per_image: dict[str, float]
    f1max_global: dict[str, float]
    f1max_per_image: dict[str, float]
    n_queries: int
    n_queries_without_change: int
    num_bins: int

    def summary(self) -> dict[str, Any]:
        return {
            "tau": self.tau,
            "threshold": self.threshold,
            "global": self.global_,
            "per_image": self.per_image,
            "f1max_global": self.f1max_global,
            "f1max_per_image": self.f1max_per_image,
            "n_queries": self.n_queries,
            "n_queries_without_change": self.n_queries_without_change,
            "num_bins": self.num_bins,
            "rule": "predicted changed iff LoC >= lo + tau (hi - lo) over the label-free global range; "
            "0/0 = 0; F1max over the num_bins bin edges, one threshold per dataset",
        }


class PixelConfusion:
    """Accumulates one query at a time (maps validated by the caller); :meth:`result` at the end."""

    def __init__(self, score_range: ScoreRange, tau: float = 0.5, num_bins: int = 1000) -> None:
        self.range, self.tau, self.num_bins = score_range, float(tau), int(num_bins)
        self.threshold = score_range.absolute(tau)
        self._counts: list[Tensor] = []  # (3,) tp, fp, fn at the threshold
        self._pos: list[Tensor] = []  # (B,) positives per bin
        self._neg: list[Tensor] = []

    def add(self, loc: Tensor, truth: Tensor) -> Tensor:
        """One query: its LoC map (H, W) and ground-truth union (H, W) bool."""
        bins = self.range.bins(loc, self.num_bins)
        return self.add_binned(self.range.at_least(loc, self.threshold), truth, bins)

    def add_binned(self, pred: Tensor, truth: Tensor, bins: Tensor) -> Tensor:
        """One query from its prediction at the threshold and its scores' bins; returns its (B, 2)
        histogram of negatives / positives per bin (shared with AUPRO)."""
        tp = int(torch.count_nonzero(pred & truth))
        n_pred, n_true = int(torch.count_nonzero(pred)), int(torch.count_nonzero(truth))
        self._counts.append(torch.tensor([tp, n_pred - tp, n_true - tp]))
        idx = bins.flatten() * 2 + truth.flatten()
        hist = torch.bincount(idx, minlength=2 * self.num_bins).reshape(self.num_bins, 2)
        self._neg.append(hist[:, 0])
        self._pos.append(hist[:, 1])
        return hist

    def result(self) -> ConfusionResult:
        counts = torch.stack(self._counts)  # (n, 3)
        tp, fp, fn = counts.unbind(1)
        glob = {k: float(v) for k, v in ratios(tp.sum(), fp.sum(), fn.sum()).items()}
        per = {k: float(v.mean()) for k, v in ratios(tp, fp, fn).items()}
        # cumulative counts from the top bin: predicting "changed" for bins >= b, b = 0..B
        pos, neg = torch.stack(self._pos), torch.stack(self._neg)  # (n, B)
        zero = torch.zeros((pos.shape[0], 1), dtype=pos.dtype)
        tp_b = torch.cat([pos.flip(1).cumsum(1).flip(1), zero], 1)  # (n, B + 1)
        fp_b = torch.cat([neg.flip(1).cumsum(1).flip(1), zero], 1)
        fn_b = pos.sum(1, keepdim=True) - tp_b
        g = ratios(tp_b.sum(0), fp_b.sum(0), fn_b.sum(0))
        bg = int(torch.argmax(g["f1"]))  # first (lowest) edge of the maximum
        p = ratios(tp_b, fp_b, fn_b)
        mean_f1 = p["f1"].mean(0)
        bp = int(torch.argmax(mean_f1))
        f1max_global = {k: float(v[bg]) for k, v in g.items()}
        f1max_global["threshold"] = self.range.edge(bg, self.num_bins)
        f1max_global["tau"] = bg / self.num_bins
        f1max_per = {"f1": float(mean_f1[bp]), "threshold": self.range.edge(bp, self.num_bins)}
        f1max_per["tau"] = bp / self.num_bins
        return ConfusionResult(
            self.tau,
            self.threshold,
            glob,
            per,
            f1max_global,
            f1max_per,
            int(counts.shape[0]),
            int((pos.sum(1) == 0).sum()),
            self.num_bins,
        )
