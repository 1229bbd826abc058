"""The shared retrieval step of the reference-based baselines: which map images a query is compared with.

In the GT-viewpoint setting the GT reference is the single hypothesis (no search). In the
simultaneous setting :class:`ReferenceRetrieval` searches the query's database with LCD-ICD's own
machinery — the cached map index (:func:`~lcdicd_zoo.retrieval.map_index.prepare_map_index`) and
NBNN (:func:`~lcdicd_zoo.retrieval.lcd_search`) — and returns the ``n_hypotheses`` best map images,
best first (architecture §6.10). ``retrieval=lcd`` uses the run's proposals and feature (so its
hypotheses are LCD-ICD's); ``retrieval=global`` the full image only, i.e. the nearest neighbours of
one global descriptor per image.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.detector import Query
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.markers import Batch, Count, Weight
from lcdicd_zoo.proposals.base import proposal_boxes, reads_image
from lcdicd_zoo.retrieval.database import FeatureDatabase, lcd_search
from lcdicd_zoo.retrieval.map_index import encode_batch, encode_ragged, prepare_map_index
from lcdicd_zoo.retrieval.nbnn import Distance, OprWeighting


class ReferenceRetrieval:
    """NBNN over bags of part features (``proposal`` + ``feature``), the ``n_hypotheses`` best, best first.

    A detector compares the query with the best ``top`` of them (1 = top-1; more than Y = all Y) and
    pools their maps.
    """

    def __init__(
        self,
        proposal: Any,
        feature: FeatureExtractor,
        n_hypotheses: Count = 10,
        top: Count = 1,
        w_full: Weight = 1.0,
        w_opr: Weight = 1.0 / 20,
        squared: bool = False,
        opr_weighting: OprWeighting = "paper_total",
        distance: Distance = "exact",
        batch_images: Batch = 16,
        cache_features: bool = True,
        progress: bool = True,
    ) -> None:
        if top < 1:
            raise ValueError(f"retrieval.top must be >= 1, got {top}")
        self.proposal, self.feature = proposal, feature
        self.n_hypotheses, self.top = int(n_hypotheses), int(top)
        self.search = {
            "w_full": float(w_full),
            "w_opr": float(w_opr),
            "squared": bool(squared),
            "opr_weighting": str(opr_weighting),
            "distance": distance,
        }
        self.batch_images, self.cache_features, self.progress = (
            int(batch_images),
            bool(cache_features),
            progress,
        )
        self.database: FeatureDatabase | None = None

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        self.database, _ = prepare_map_index(
            bench,
            self.proposal,
            self.feature,
            context,
            use_cache=self.cache_features,
            batch_images=self.batch_images,
            progress=self.progress,
            owner="retrieval",
        )

    def find(self, query: Query) -> tuple[Tensor, Tensor | None]:
        """(hypothesis ids (Y,), NBNN scores (Y,) or None): the GT reference alone when the query has one."""
        if query.gt_reference_id is not None:
            return torch.tensor([int(query.gt_reference_id)]), None
        if self.database is None:
            raise RuntimeError("prepare() first")
        dev = self.database.feats.device
        image = query.image.to(dev)  # an oracle proposal (gt) gets no annotations here: grid5
        boxes = proposal_boxes(self.proposal, image)
        if reads_image(self.proposal):
            feats = encode_ragged(image[None], [boxes], self.feature)[0]
        else:
            feats = encode_batch(image[None], self.proposal, self.feature, boxes)[0]
        db = self.database.subset(query.database_ids.to(dev))
        found = lcd_search(feats, db, self.n_hypotheses, **self.search)
        return found.hypothesis_ids.cpu(), found.hypothesis_scores.cpu()


def load_reference_rgb(bench: Benchmark, image_id: int, size: tuple[int, int]) -> np.ndarray:
    """Map image ``image_id`` as uint8 RGB (H, W, 3) at ``size`` = (H, W) of the query.

    A reference of another size is resized to the query's (area interpolation when shrinking,
    bilinear when enlarging), so every pixel comparison is between images of one size.
    """
    rgb = bench.load_image(int(image_id))
    h, w = size
    if rgb.shape[:2] != (h, w):
        shrink = rgb.shape[0] * rgb.shape[1] > h * w
        rgb = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_LINEAR)
    return rgb


def load_reference(bench: Benchmark, image_id: int, size: tuple[int, int]) -> Tensor:
    """Map image ``image_id`` as (3, H, W) floats in [0, 1] at ``size`` = (H, W) of the query
    (:func:`load_reference_rgb`, then ``to_tensor``)."""
    return to_tensor(load_reference_rgb(bench, image_id, size))
