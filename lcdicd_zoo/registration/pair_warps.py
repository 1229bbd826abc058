"""Each query's GT reference registered to the query once per eval, for temporal consistency.

The engine's :class:`~lcdicd_zoo.evaluation.protocol.temporal.PairWarper`: a map drawn in the reference's
frame (a method's swapped map) is resized to the query's size, as
:func:`~lcdicd_zoo.retrieval.reference.load_reference` resizes the reference, and warped by the
homography that registers the reference to the query
(:class:`~lcdicd_zoo.registration.homography.HomographyRegistration`, estimated on the images
once per pair and reused by every method). Where registration fails, the map is compared unwarped
(logged, counted).
"""

from __future__ import annotations

import logging

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.registration.homography import HomographyRegistration, to_uint8, warp_to_query
from lcdicd_zoo.retrieval.reference import load_reference

log = logging.getLogger(__name__)


class GTPairWarps:
    """Reference → query homographies of the GT pairs, one registration per query (cached)."""

    def __init__(self, bench: Benchmark, registration: HomographyRegistration | None = None) -> None:
        self.bench = bench
        self.registration = registration or HomographyRegistration()
        self.homographies: dict[int, np.ndarray | None] = {}

    def homography(self, query_id: int, size: tuple[int, int]) -> np.ndarray | None:
        if query_id not in self.homographies:
            query = to_tensor(self.bench.load_image(self.bench.image(query_id)))
            ref = load_reference(self.bench, self.bench.reference_of(query_id), size)
            found = self.registration(to_uint8(query), to_uint8(ref))
            if found.homography is None:
                log.warning(
                    "temporal: query %d: registration failed (%s); compared unwarped", query_id, found.reason
                )
            self.homographies[query_id] = found.homography
        return self.homographies[query_id]

    def to_query(self, query_id: int, loc: Tensor, size: tuple[int, int]) -> tuple[Tensor, Tensor]:
        if tuple(loc.shape) != size:
            loc = F.interpolate(loc[None, None].float(), size=size, mode="bilinear", align_corners=False)[
                0, 0
            ]
        homography = self.homography(query_id, size)
        if homography is None:
            return loc.float(), torch.ones(size, dtype=torch.bool)
        warped, covered = warp_to_query(loc[None].float(), homography, size)
        return warped[0], covered

    @property
    def failed(self) -> int:
        """Pairs whose registration failed so far."""
        return sum(h is None for h in self.homographies.values())
