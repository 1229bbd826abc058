"""``method=feature_diff``: per-location distance between the dense feature maps of query and reference.

``backbone`` is any feature extractor with a spatial ``feature_map`` (architecture §6.11): the
generic AE's encoder (the default) or a torchvision backbone with local weights
(``feature@method.feature_diff.backbone=torchvision``). Both images go through it in one batch; with
``normalize`` each location's feature vector is L2-normalised first; the distance map is resized
bilinearly to the query.
With a registration, reference pixels the warp leaves uncovered are filled with the query's own
pixels before encoding (so the border of the warp creates no feature difference), and their LoC is
``uncovered_loc`` as for every aligned baseline.
"""

from __future__ import annotations

from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.features.base import FeatureExtractor, require_feature_map
from lcdicd_zoo.models.reference.detector import ReferenceDetector
from lcdicd_zoo.registration.homography import HomographyRegistration
from lcdicd_zoo.retrieval.reference import ReferenceRetrieval


def feature_distance(maps: Tensor, size: tuple[int, int], normalize: bool = True) -> Tensor:
    """(2, C, h, w) maps of query and reference -> (H, W) L2 distance per location, bilinear to ``size``."""
    if normalize:
        maps = F.normalize(maps, dim=1)
    d = (maps[0] - maps[1]).norm(dim=0)
    return F.interpolate(d[None, None], size=size, mode="bilinear", align_corners=False)[0, 0]


class FeatureDiffDetector(ReferenceDetector):
    """LoC = ``|φ(q) − φ(r)|`` per feature-map location (φ L2-normalised per location), upsampled."""

    def __init__(
        self,
        backbone: FeatureExtractor,
        retrieval: ReferenceRetrieval,
        pooling: Any,
        normalize: bool = True,
        registration: HomographyRegistration | None = None,
        uncovered_loc: float = 0.0,
    ) -> None:
        super().__init__(retrieval, pooling, registration, uncovered_loc)
        require_feature_map(backbone, "method feature_diff")
        self.backbone, self.normalize = backbone, bool(normalize)

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        super().prepare(bench, context)
        self.backbone.prepare(bench, context)
        self.backbone.to(context.device)

    def pair_loc(self, query: Tensor, reference: Tensor, covered: Tensor | None) -> Tensor:
        if covered is not None:
            reference = torch.where(covered, reference, query)
        maps = self.backbone.feature_map(torch.stack([query, reference]).to(self.device))
        return feature_distance(maps, tuple(query.shape[-2:]), self.normalize).cpu()
