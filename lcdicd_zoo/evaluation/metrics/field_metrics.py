"""The change-detection field's numbers beside top-X: pixel P / R / F1 / IoU and F1max in both
conventions (:mod:`.pixel_confusion`), AUPRO (:mod:`.aupro`), box and mask AP@0.5 (:mod:`.box_ap`).

All of them read the same label-free score range (the global min / max LoC of the evaluated maps,
:mod:`.thresholds`) and the same ground truth (:mod:`.regions`), one query at a time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from torch import Tensor

from lcdicd_zoo.evaluation.inputs import ProtocolInputError
from lcdicd_zoo.evaluation.metrics.aupro import AUPROAccumulator, AUPROResult
from lcdicd_zoo.evaluation.metrics.box_ap import APResult, DetectionAccumulator
from lcdicd_zoo.evaluation.metrics.pixel_confusion import ConfusionResult, PixelConfusion
from lcdicd_zoo.evaluation.metrics.regions import QueryTruth
from lcdicd_zoo.evaluation.metrics.thresholds import ScoreRange


@dataclass(frozen=True)
class FieldSettings:
    """``eval.field.*`` in ``conf/eval.yaml``."""

    enabled: bool = True
    tau: float = 0.5  # pixel threshold: LoC >= lo + tau (hi - lo)
    box_tau: float = 0.5  # threshold of the change boxes, likewise
    num_bins: int = 1000  # bin edges tried for F1max and the AUPRO curve
    fpr_limit: float = 0.3  # AUPRO integrates FPR up to this
    iou_threshold: float = 0.5  # AP's match criterion

    def __post_init__(self) -> None:
        if not (0 <= self.tau <= 1 and 0 <= self.box_tau <= 1):
            raise ProtocolInputError(f"eval.field.tau, box_tau must be in [0, 1]: {self.tau}, {self.box_tau}")
        if not (1 <= self.num_bins <= 1_000_000):
            raise ProtocolInputError(f"eval.field.num_bins must be in 1 .. 10^6, got {self.num_bins}")
        if not (0 < self.fpr_limit <= 1 and 0 < self.iou_threshold <= 1):
            raise ProtocolInputError("eval.field.fpr_limit and iou_threshold must be in (0, 1]")


@dataclass(frozen=True)
class FieldMetrics:
    pixels: ConfusionResult
    aupro: AUPROResult
    ap: APResult
    score_range: tuple[float, float]

    def summary(self) -> dict[str, Any]:
        return {
            "score_range": list(self.score_range),
            "pixels": self.pixels.summary(),
            "aupro": self.aupro.summary(),
            "ap": self.ap.summary(),
        }


class FieldAccumulator:
    def __init__(self, settings: FieldSettings, lo: float, hi: float, *, regions: bool) -> None:
        """``regions``: also the mask AP (some annotation carries a segmentation)."""
        self.range = ScoreRange(lo, hi)
        s = settings
        self.pixels = PixelConfusion(self.range, s.tau, s.num_bins)
        self.aupro = AUPROAccumulator(self.range, s.num_bins, s.fpr_limit)
        self.ap = DetectionAccumulator(self.range.absolute(s.box_tau), s.box_tau, s.iou_threshold, regions)

    def add(self, loc: Tensor, truth: QueryTruth) -> None:
        """One query's validated LoC map and its ground truth."""
        bins = self.range.bins(loc, self.pixels.num_bins)  # binned once for F1max and AUPRO
        pred = self.range.at_least(loc, self.pixels.threshold)
        hist = self.pixels.add_binned(pred, truth.union, bins)
        self.aupro.add_binned(bins, truth.union, hist[:, 0])
        self.ap.add(loc, truth.boxes, truth.regions)

    def result(self) -> FieldMetrics:
        return FieldMetrics(
            self.pixels.result(), self.aupro.result(), self.ap.result(), (self.range.lo, self.range.hi)
        )
