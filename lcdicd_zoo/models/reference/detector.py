"""The frame of every reference-based baseline: find the references, register them, compare, pool.

Per query (architecture §6.10): the hypotheses from
:class:`~lcdicd_zoo.retrieval.reference.ReferenceRetrieval` (the GT reference alone in the
GT-viewpoint setting); for each of the best ``retrieval.top`` of them, the reference at the query's
size (:func:`~lcdicd_zoo.retrieval.reference.load_reference`), optionally registered to the query
(:class:`~lcdicd_zoo.registration.homography.HomographyRegistration`; a failed registration falls
back to the unaligned reference, with a logged warning and a count in ``metrics.json``), then the subclass's
:meth:`ReferenceDetector.pair_loc`; pixels the warped reference does not cover get ``uncovered_loc``;
the maps are pooled pixel-wise (``pooling``, min by default, as LCD-ICD pools). Every
hypothesis is returned, so LCD recall is reported for the baseline as for LCD-ICD.

Work done once, whatever the path (same results bit for bit): each map image is decoded at a query
size once per run and kept (an LRU of ``reference_cache`` images, uint8), and with a registration the
query's keypoints are found once per query and a map image's once per run (kept with it), not once
per pair. ``batched=true`` compares the query with all its references in one
:meth:`ReferenceDetector.batch_loc` call (the subclass's batched kernels; float32, within rounding of
the per-pair path, which ``batched=false`` keeps bit for bit).
"""

from __future__ import annotations

import logging
import time
from abc import abstractmethod
from collections import Counter, OrderedDict
from typing import Any

import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.registration.homography import (
    HomographyRegistration,
    Keypoints,
    grey,
    to_uint8,
    warp_to_query,
)
from lcdicd_zoo.retrieval.reference import ReferenceRetrieval, load_reference_rgb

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
        batched: bool = False,
        reference_cache: int = 512,
    ) -> None:
        self.retrieval, self.pooling = retrieval, pooling
        self.registration, self.uncovered_loc = registration, float(uncovered_loc)
        self.batched, self.reference_cache = bool(batched), int(reference_cache)
        self.bench: Benchmark | None = None
        self.counts: Counter[str] = Counter()
        # (map id, H, W) -> (its uint8 RGB at that size, its keypoints once a registration found them)
        self._refs: OrderedDict[tuple[int, int, int], list[Any]] = OrderedDict()

    @property
    def name(self) -> str:
        return type(self).__name__

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        self.bench, self.device = bench, context.device
        self.counts = Counter()
        self._refs = OrderedDict()
        self.retrieval.prepare(bench, context)

    def _reference(self, image_id: int, size: tuple[int, int]) -> list[Any]:
        """[uint8 RGB (H, W, 3) of map image ``image_id`` at ``size``, its keypoints or None], cached."""
        key = (int(image_id), *size)
        entry = self._refs.get(key)
        if entry is None:
            entry = [load_reference_rgb(self.bench, image_id, size), None]
            self._refs[key] = entry
            if len(self._refs) > self.reference_cache:
                self._refs.popitem(last=False)  # least recently used
        else:
            self._refs.move_to_end(key)
        return entry

    @abstractmethod
    def pair_loc(self, query: Tensor, reference: Tensor, covered: Tensor | None) -> Tensor:
        """(H, W) LoC of ``query`` against ``reference`` (both (3, H, W) in [0, 1]); ``covered`` (H, W)
        bool marks the pixels the (warped) reference covers, None = all of them."""

    def align(
        self,
        query: Query,
        reference: Tensor,
        query_rgb: np.ndarray | None = None,
        reference_rgb: np.ndarray | None = None,
        keypoints: tuple[Keypoints | None, Keypoints | None] = (None, None),
    ) -> tuple[Tensor, Tensor | None]:
        """The reference registered to the query and its coverage; unaligned (coverage None) without
        registration or when it fails. The uint8 images and their keypoints may be given (found once)."""
        if self.registration is None:
            return reference, None
        q_rgb = to_uint8(query.image) if query_rgb is None else query_rgb
        r_rgb = to_uint8(reference) if reference_rgb is None else reference_rgb
        found = self.registration(q_rgb, r_rgb, *keypoints)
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
        pairs: list[tuple[Tensor, Tensor | None]] = []
        query_rgb = query_keys = None
        if self.registration is not None:  # the query's uint8 image and keypoints, once for every pair
            query_rgb = to_uint8(query.image)
            if self.registration.features != "none":
                query_keys = self.registration.keypoints(grey(query_rgb))
        for ref_id in ids[: self.retrieval.top].tolist():  # the best `top` hypotheses (1 to Y images)
            ta = time.perf_counter()
            entry = self._reference(ref_id, (h, w))
            reference = to_tensor(entry[0])
            tb = time.perf_counter()
            if query_keys is not None and entry[1] is None:
                entry[1] = self.registration.keypoints(grey(entry[0]))
            reference, covered = self.align(query, reference, query_rgb, entry[0], (query_keys, entry[1]))
            t_load, t_register = t_load + tb - ta, t_register + time.perf_counter() - tb
            if self.batched:
                pairs.append((reference, covered))
                continue
            maps.append(self._fill(self.pair_loc(query.image, reference, covered).float(), covered))
        if self.batched:
            references = torch.stack([r for r, _ in pairs])
            coverage = None
            if any(c is not None for _, c in pairs):  # an unaligned reference covers every pixel
                full = torch.ones((h, w), dtype=torch.bool)
                coverage = torch.stack([full if c is None else c for _, c in pairs])
            locs = self.batch_loc(query.image, references, coverage).float()
            maps = list(locs if coverage is None else torch.where(coverage, locs, self.uncovered_loc))
        loc = self.pooling(torch.stack(maps), None if scores is None else scores[: len(maps)])
        t2 = time.perf_counter()
        timings = {"retrieval": t1 - t0, "load_reference": t_load, "compare": t2 - t1 - t_load - t_register}
        if self.registration is not None:
            timings["register"] = t_register
        return Prediction(loc=loc.cpu(), hypothesis_ids=ids, hypothesis_scores=scores, timings=timings)

    def _fill(self, loc: Tensor, covered: Tensor | None) -> Tensor:
        """``loc`` with ``uncovered_loc`` where the warped reference does not cover the query."""
        if covered is None:
            return loc
        return torch.where(covered, loc, torch.full_like(loc, self.uncovered_loc))

    def batch_loc(self, query: Tensor, references: Tensor, covered: Tensor | None) -> Tensor:
        """(Y, H, W) LoC of ``query`` (3, H, W) against each of ``references`` (Y, 3, H, W); ``covered``
        (Y, H, W) bool or None (all covered). This default calls :meth:`pair_loc` per reference; a
        subclass with batched kernels overrides it."""
        masks = [None] * len(references) if covered is None else list(covered)
        return torch.stack(
            [self.pair_loc(query, r, m).float() for r, m in zip(references, masks, strict=True)]
        )

    def diagnostics(self) -> dict[str, Any]:
        if self.registration is None:
            return {}
        return {"registration": {k: int(self.counts.get(k, 0)) for k in ("features", "ecc", "failed")}}
