"""The frame of every reference-based baseline: find the references, register them, compare, pool.

Per query (architecture §6.10): the hypotheses from :class:`~.retrieval.ReferenceRetrieval` (the GT
reference alone in the GT-viewpoint setting); for each of the best ``retrieval.top`` of them, the reference
at the query's size (:func:`~.retrieval.load_reference`), optionally registered to the query
(:class:`~.registration.HomographyRegistration`; a failed registration falls back to the unaligned
reference, with a logged warning and a count in ``metrics.json``), then the subclass's
:meth:`ReferenceDetector.pair_loc`; pixels the warped reference does not cover get ``uncovered_loc``;
the maps are pooled pixel-wise (``pooling``, min by default, as LCD-ICD pools). Every
hypothesis is returned, so LCD recall is reported for the baseline as for LCD-ICD.
"""

from __future__ import annotations

import logging
import time
from abc import abstractmethod
from collections import Counter
from typing import Any

import torch
from torch import Tensor

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.models.reference.registration import HomographyRegistration, to_uint8, warp_to_query
from lcdicd_zoo.models.reference.retrieval import ReferenceRetrieval, load_reference

log = logging.getLogger(__name__)

#: failed registrations logged one by one per method; the rest are counted only
WARN_LIMIT = 5


class ReferenceDetector(ChangeDetector):
    """Compares a query with its (retrieved or given) references; subclasses define :meth:`pair_loc`."""

    retrieves = True
    swaps = True  # the pair is explicit: any image may be the query, any other its given reference

    def __init__(
        self,
        retrieval: ReferenceRetrieval,
        pooling: Any,
        registration: HomographyRegistration | None = None,
        uncovered_loc: float = 0.0,
    ) -> None:
        self.retrieval, self.pooling = retrieval, pooling
        self.registration, self.uncovered_loc = registration, float(uncovered_loc)
        self.bench: Benchmark | None = None
        self.counts: Counter[str] = Counter()

    @property
    def name(self) -> str:
        return type(self).__name__

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        self.bench, self.device = bench, context.device
        self.counts = Counter()
        self.retrieval.prepare(bench, context)

    @abstractmethod
    def pair_loc(self, query: Tensor, reference: Tensor, covered: Tensor | None) -> Tensor:
        """(H, W) LoC of ``query`` against ``reference`` (both (3, H, W) in [0, 1]); ``covered`` (H, W)
        bool marks the pixels the (warped) reference covers, None = all of them."""

    def align(self, query: Query, reference: Tensor) -> tuple[Tensor, Tensor | None]:
        """The reference registered to the query and its coverage; unaligned (coverage None) without
        registration or when it fails."""
        if self.registration is None:
            return reference, None
        found = self.registration(to_uint8(query.image), to_uint8(reference))
        self.counts[found.method] += 1
        if found.homography is None:
            n = self.counts["failed"]
            if n <= WARN_LIMIT:
                log.warning(
                    "%s: query %d: registration failed (%s); unaligned fallback%s",
                    self.name,
                    query.record.id,
                    found.reason,
                    " (further failures are only counted, in metrics.json)" if n == WARN_LIMIT else "",
                )
            return reference, None
        return warp_to_query(reference, found.homography, tuple(query.image.shape[-2:]))

    def predict(self, query: Query) -> Prediction:
        if self.bench is None:
            raise RuntimeError("prepare() first")
        h, w = query.image.shape[-2:]
        t0 = time.perf_counter()
        ids, scores = self.retrieval.find(query)
        t1 = time.perf_counter()
        maps, t_load, t_register = [], 0.0, 0.0
        for ref_id in ids[: self.retrieval.top].tolist():  # the best `top` hypotheses (1 to Y images)
            ta = time.perf_counter()
            reference = load_reference(self.bench, ref_id, (h, w))
            tb = time.perf_counter()
            reference, covered = self.align(query, reference)
            t_load, t_register = t_load + tb - ta, t_register + time.perf_counter() - tb
            loc = self.pair_loc(query.image, reference, covered).float()
            if covered is not None:
                loc = torch.where(covered, loc, torch.full_like(loc, self.uncovered_loc))
            maps.append(loc)
        loc = self.pooling(torch.stack(maps), None if scores is None else scores[: len(maps)])
        t2 = time.perf_counter()
        timings = {"retrieval": t1 - t0, "load_reference": t_load, "compare": t2 - t1 - t_load - t_register}
        if self.registration is not None:
            timings["register"] = t_register
        return Prediction(loc=loc.cpu(), hypothesis_ids=ids, hypothesis_scores=scores, timings=timings)

    def diagnostics(self) -> dict[str, Any]:
        if self.registration is None:
            return {}
        return {"registration": {k: int(self.counts.get(k, 0)) for k in ("features", "ecc", "failed")}}
