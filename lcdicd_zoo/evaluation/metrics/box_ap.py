"""Box AP@0.5 (VOC-style, class-agnostic, as CYWS reports it) of change boxes cut from the LoC maps.

- **Detections** of a query: the 8-connected components of ``LoC >= t`` (t = ``lo + tau (hi - lo)``,
  :mod:`.thresholds`); a component's box is its tight pixel box ``[x, y, w, h]`` (pixel edges), its
  score the maximum LoC inside it.
- **Matching** (per query, PASCAL VOC's rule): detections in descending score (ties keep component
  order); each takes the annotation of largest IoU (the first on ties); it is a true positive when
  that IoU >= ``iou_threshold`` and no higher-scored detection of the query took the same
  annotation, else a false positive. Vectorised: the TPs are the first detection of each
  (annotation) group among those over the threshold.
- **AP**: all detections of all queries in descending score (stable: query id, then the order
  above); precision / recall after each (recall over all annotations); AP = sum over recall steps of
  the step times the precision envelope (the maximum precision at any higher recall), VOC 2010+'s
  "all points" area, as CYWS's voc_eval.
- Box IoU is of the areas of the ``[x, x + w) x [y, y + h)`` boxes (continuous, COCO's convention;
  VOC's +1 on integer corners is not used). **Region AP** matches the detections' pixel sets to the
  annotations' regions (:mod:`.regions`: segmentation masks where given) by pixel IoU instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.data.masks import components
from lcdicd_zoo.evaluation.metrics.thresholds import ScoreRange


@dataclass(frozen=True)
class Detections:
    """One query's change detections: ``labels`` (H, W) int64 (0 = none, k = detection k - 1)."""

    boxes: Tensor  # (n, 4) float64 [x, y, w, h]
    scores: Tensor  # (n,) float64
    labels: Tensor


def detect_changes(loc: Tensor, threshold: float, connectivity: int = 8) -> Detections:
    """Components of ``loc >= threshold``, their tight boxes and max scores (one scatter, no loop)."""
    n, labels, stats = components(ScoreRange.at_least(loc, threshold).numpy(), connectivity)
    lab = torch.from_numpy(labels).long()
    scores = torch.full((n + 1,), -torch.inf, dtype=loc.dtype)
    scores = scores.scatter_reduce(0, lab.flatten(), loc.flatten(), "amax").to(torch.float64)
    boxes = torch.from_numpy(stats[:, :4].astype(np.float64)).reshape(n, 4)
    return Detections(boxes, scores[1:], lab)


def box_iou_matrix(a: Tensor, b: Tensor) -> Tensor:
    """(n, m) IoU of COCO boxes ``a`` (n, 4) and ``b`` (m, 4), as areas of continuous boxes."""
    ax0, ay0, aw, ah = a.to(torch.float64).unbind(1)
    bx0, by0, bw, bh = b.to(torch.float64).unbind(1)

    def overlap(a0: Tensor, a_len: Tensor, b0: Tensor, b_len: Tensor) -> Tensor:
        hi = torch.minimum((a0 + a_len)[:, None], (b0 + b_len)[None])
        return (hi - torch.maximum(a0[:, None], b0[None])).clamp(min=0)

    iw, ih = overlap(ax0, aw, bx0, bw), overlap(ay0, ah, by0, bh)
    inter = iw * ih
    union = (aw * ah)[:, None] + (bw * bh)[None] - inter
    return torch.where(union > 0, inter / union.clamp(min=1e-300), torch.zeros_like(inter))


def region_iou_matrix(labels: Tensor, n: int, regions: Tensor) -> Tensor:
    """(n, m) pixel IoU of the detections of ``labels`` (0 = none, 1..n) and ``regions`` (m, H, W).

    Intersections by one bincount over the (region, detection label) pairs of the region pixels.
    """
    m = regions.shape[0]
    if n == 0 or m == 0:
        return torch.zeros((n, m), dtype=torch.float64)
    r_idx, pix = regions.reshape(m, -1).nonzero(as_tuple=True)
    lab = labels.flatten()
    inter = torch.bincount(r_idx * (n + 1) + lab[pix], minlength=m * (n + 1)).reshape(m, n + 1)[:, 1:].T
    det_area = torch.bincount(lab, minlength=n + 1)[1:]
    reg_area = regions.reshape(m, -1).sum(1)
    union = det_area[:, None] + reg_area[None] - inter
    return (inter / union.clamp(min=1)).to(torch.float64)


def voc_true_positives(scores: Tensor, ious: Tensor, iou_threshold: float = 0.5) -> Tensor:
    """Bool (n,): which of one query's detections are true positives under VOC's greedy rule."""
    n, m = ious.shape
    if n == 0 or m == 0:
        return torch.zeros(n, dtype=torch.bool)
    order = torch.sort(scores, descending=True, stable=True).indices
    best_iou, best = ious.max(dim=1)  # torch.max returns the first index of the maximum
    ok = best_iou[order] >= iou_threshold
    claimed = torch.where(ok, best[order], torch.full_like(best[order], -1))
    # the first detection (in score order) of each claimed annotation is the true positive
    first = torch.full((m + 1,), n, dtype=torch.long)
    pos = torch.arange(n)
    first = first.scatter_reduce(0, claimed + 1, pos, "amin")
    tp_sorted = ok & (first[claimed + 1] == pos)
    tp = torch.zeros(n, dtype=torch.bool)
    tp[order] = tp_sorted
    return tp


def voc_ap(scores: Tensor, tp: Tensor, n_gt: int) -> float:
    """All-points VOC AP of detections (pooled over queries, in query order) against ``n_gt`` objects."""
    if n_gt == 0:
        return float("nan")
    if scores.numel() == 0:
        return 0.0
    order = torch.sort(scores, descending=True, stable=True).indices
    hits = tp[order].to(torch.float64)
    tp_c = hits.cumsum(0)
    prec = tp_c / torch.arange(1, hits.numel() + 1, dtype=torch.float64)
    rec = tp_c / n_gt
    mrec = torch.cat([torch.zeros(1, dtype=torch.float64), rec, torch.ones(1, dtype=torch.float64)])
    mpre = torch.cat([torch.zeros(1, dtype=torch.float64), prec, torch.zeros(1, dtype=torch.float64)])
    mpre = mpre.flip(0).cummax(0).values.flip(0)  # precision envelope
    step = mrec[1:] - mrec[:-1]
    return float((step * mpre[1:]).sum())


@dataclass(frozen=True)
class APResult:
    box_ap: float
    region_ap: float | None  # None when no annotation carries a segmentation
    n_detections: int
    n_objects: int
    tau: float
    threshold: float
    iou_threshold: float

    def summary(self) -> dict[str, Any]:
        return {
            "box_ap": self.box_ap,
            "mask_ap": self.region_ap,
            "n_detections": self.n_detections,
            "n_objects": self.n_objects,
            "tau": self.tau,
            "threshold": self.threshold,
            "iou_threshold": self.iou_threshold,
            "rule": "detections = 8-connected components of LoC >= threshold, score = max LoC; VOC greedy "
            "matching per query, all-points AP, class-agnostic; mask AP by pixel IoU with the regions",
        }


class DetectionAccumulator:
    def __init__(
        self, threshold: float, tau: float, iou_threshold: float = 0.5, regions: bool = False
    ) -> None:
        self.threshold, self.tau, self.iou_threshold, self.regions = threshold, tau, iou_threshold, regions
        self._scores: list[Tensor] = []
        self._tp_box: list[Tensor] = []
        self._tp_region: list[Tensor] = []
        self._n_gt = 0

    def add(self, loc: Tensor, boxes: Tensor, regions: Tensor) -> None:
        """One query: its LoC map, annotated boxes (m, 4) and regions (m, H, W)."""
        det = detect_changes(loc, self.threshold)
        self._scores.append(det.scores)
        box_ious = box_iou_matrix(det.boxes, boxes)
        self._tp_box.append(voc_true_positives(det.scores, box_ious, self.iou_threshold))
        if self.regions:
            ious = region_iou_matrix(det.labels, det.scores.numel(), regions)
            self._tp_region.append(voc_true_positives(det.scores, ious, self.iou_threshold))
        self._n_gt += int(boxes.shape[0])

    def result(self) -> APResult:
        scores = torch.cat(self._scores) if self._scores else torch.zeros(0, dtype=torch.float64)
        tp_box = torch.cat(self._tp_box) if self._tp_box else torch.zeros(0, dtype=torch.bool)
        box = voc_ap(scores, tp_box, self._n_gt)
        region = voc_ap(scores, torch.cat(self._tp_region), self._n_gt) if self.regions else None
        return APResult(
            box, region, int(scores.numel()), self._n_gt, self.tau, self.threshold, self.iou_threshold
        )
