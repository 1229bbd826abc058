"""Temporal consistency: does a method draw the same change map when t0 and t1 swap places?

The scene-change literature (GeSCF, CVPR 2025) reports that models give different masks for
(t0, t1) and (t1, t0). Here, in the GT-viewpoint setting (the pair is the protocol's: a query and
its GT reference), each method that compares a query with one given reference
(:attr:`~lcdicd_zoo.detector.ChangeDetector.swaps`) is run a second time with the two images
exchanged; the swapped map, drawn in the reference's frame, is brought back into the query's frame
by a homography estimated once per pair and shared by every method (the :class:`PairWarper` the
command hands in), and compared with the forward
map on the query pixels the warped reference covers. Exact definition: docs/architecture.md §7.1.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.detector import ChangeDetector, Query
from lcdicd_zoo.evaluation.inputs import ProtocolInputError, as_loc_map
from lcdicd_zoo.evaluation.metrics.regions import query_truth
from lcdicd_zoo.evaluation.protocol.locstore import LocStore

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TemporalSettings:
    """``eval.temporal.*`` in ``conf/eval.yaml``."""

    enabled: bool = False
    top_fraction: float = 0.2  # each map is binarised at its own top fraction of covered pixels

    def __post_init__(self) -> None:
        if not 0 < self.top_fraction <= 1:
            raise ProtocolInputError(f"eval.temporal.top_fraction must be in (0, 1], got {self.top_fraction}")


@dataclass(frozen=True)
class TemporalResult:
    """One method's agreement between its forward and swapped maps over the evaluated pairs."""

    pairs: int  # pairs compared (a pair whose warped reference covers no query pixel is left out, counted)
    uncovered: int
    iou: float  # mean over pairs of the IoU of the two maps' top-fraction pixel sets
    auroc_forward: float | None  # pixel AUROC of the forward maps on the covered pixels (None: one class)
    auroc_swapped: float | None  # the same pixels, scored by the swapped maps warped back
    unwarped: int  # pairs compared without a warp (their registration failed; one count per eval)
    top_fraction: float
    seconds: float  # the swapped predictions and their comparison

    def summary(self) -> dict[str, float | int | None]:
        return {
            "pairs": self.pairs,
            "uncovered_pairs": self.uncovered,
            "unwarped_pairs": self.unwarped,
            "top_fraction": self.top_fraction,
            "iou": self.iou,
            "auroc_forward": self.auroc_forward,
            "auroc_swapped": self.auroc_swapped,
            "seconds": self.seconds,
        }


def top_set(values: Tensor, covered: Tensor, fraction: float) -> Tensor:
    """The covered pixels whose value is at least the ``ceil(fraction * n)``-th largest of the ``n``
    covered values (ties at that value are all in); (H, W) bool."""
    inside = values[covered]
    k = max(1, math.ceil(fraction * inside.numel()))
    kth = torch.topk(inside.double(), k, sorted=True).values[-1]
    return covered & (values.double() >= kth)


def auroc(scores: Tensor, labels: Tensor) -> float | None:
    """Pixel AUROC by the Mann-Whitney U statistic with average ranks for ties (exact); None when one
    class is empty. ``scores`` and ``labels`` (bool) are flat and of one length."""
    labels = labels.reshape(-1).bool()
    pos = int(labels.sum())
    neg = labels.numel() - pos
    if pos == 0 or neg == 0:
        return None
    _, inverse, counts = torch.unique(scores.reshape(-1).double(), return_inverse=True, return_counts=True)
    ends = counts.cumsum(0).double()  # 1-based rank of each tie group's last member
    mean_rank = ends - (counts.double() - 1.0) / 2.0
    rank_sum = float(mean_rank[inverse][labels].sum())
    return (rank_sum - pos * (pos + 1) / 2.0) / (pos * neg)


class PairWarper(Protocol):
    """Brings a map drawn in a query's GT reference frame into the query's frame (the engine is given
    one; :class:`lcdicd_zoo.registration.pair_warps.GTPairWarps` registers each pair once)."""

    def to_query(self, query_id: int, loc: Tensor, size: tuple[int, int]) -> tuple[Tensor, Tensor]:
        """(map (H, W), covered (H, W) bool) in query ``query_id``'s frame of ``size`` = (H, W)."""
        ...

    @property
    def failed(self) -> int:
        """Pairs compared unwarped so far because their registration failed."""
        ...


def swapped_query(bench: Benchmark, query_id: int, candidates: Tensor) -> Query:
    """The pair reversed: the query's GT reference asked as the query, the query as its reference
    (its database: the query's candidates with the reference replaced by the query)."""
    ref_id = bench.reference_of(query_id)
    rec = bench.image(ref_id)
    database = torch.where(candidates == ref_id, torch.full_like(candidates, query_id), candidates)
    return Query(rec, to_tensor(bench.load_image(rec)), database, query_id)


def temporal_consistency(
    name: str,
    detector: ChangeDetector,
    bench: Benchmark,
    queries: Sequence[int],
    candidates: Mapping[int, Tensor],
    forward: LocStore,
    settings: TemporalSettings,
    warper: PairWarper,
) -> TemporalResult:
    """Swap every pair, warp the swapped map back and compare it with the forward one (§7.1)."""
    t0 = time.perf_counter()
    ious: list[float] = []
    fwd_scores, swp_scores, truths = [], [], []
    uncovered = 0
    for qid in queries:  # one swapped prediction per pair; the per-pixel work below is vectorised
        fwd = forward[qid]
        size = (int(fwd.shape[0]), int(fwd.shape[1]))
        query = swapped_query(bench, qid, candidates[qid])
        ref = query.record  # the GT reference, asked as the query
        try:
            loc = as_loc_map(
                query.record.id, detector.predict(query).loc.detach().cpu(), (ref.height, ref.width)
            )
        except ProtocolInputError as exc:
            raise ProtocolInputError(f"method {name!r}, swapped pair of query {qid}: {exc}") from None
        back, covered = warper.to_query(qid, loc, size)
        if not bool(covered.any()):
            uncovered += 1
            continue
        a = top_set(fwd, covered, settings.top_fraction)
        b = top_set(back, covered, settings.top_fraction)
        ious.append(float((a & b).sum()) / float((a | b).sum()))
        fwd_scores.append(fwd[covered])
        swp_scores.append(back[covered])
        truths.append(query_truth(bench, qid).union[covered])
    labels = torch.cat(truths) if truths else torch.zeros(0, dtype=torch.bool)
    return TemporalResult(
        pairs=len(ious),
        uncovered=uncovered,
        iou=float(np.mean(ious)) if ious else float("nan"),
        auroc_forward=auroc(torch.cat(fwd_scores), labels) if ious else None,
        auroc_swapped=auroc(torch.cat(swp_scores), labels) if ious else None,
        unwarped=warper.failed,
        top_fraction=settings.top_fraction,
        seconds=time.perf_counter() - t0,
    )
