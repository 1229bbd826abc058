"""``method=lcdicd``: the paper's method — LCD (NBNN over a bag of OPR features) reused as ICD.

Per query, one distance matrix between its OPR features and the database's serves both the LCD
search (NBNN scores, top-Y hypotheses) and ICD (each part's rank of each hypothesis's best part,
fused pixel-wise in box space and pooled over hypotheses): :func:`lcdicd_zoo.retrieval.lcd_search` then
:func:`lcdicd_zoo.retrieval.icd_ranks`. Timed stages per query: ``features`` (proposals + crops +
extractor), ``lcd`` (distances + NBNN + top-Y), ``icd`` (ranks + fusion + pooling).
"""

from __future__ import annotations

import time
from typing import Any

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.models.lcdicd.map_index import encode_batch, prepare_map_index
from lcdicd_zoo.retrieval.database import FeatureDatabase, icd_ranks, lcd_search


class LCDICDDetector(ChangeDetector):
    """Composes a proposal method, a feature extractor, a rank-fusion rule and a hypothesis pooling."""

    retrieves = True

    def __init__(
        self,
        proposal: Any,
        feature: FeatureExtractor,
        fusion: Any,
        pooling: Any,
        n_hypotheses: int = 10,
        w_full: float = 1.0,
        w_opr: float = 1.0 / 20,
        squared: bool = False,
        distance: str = "exact",
        rank_method: str = "count",
        batch_images: int = 16,
        cache_features: bool = True,
        progress: bool = True,
    ) -> None:
        if n_hypotheses < 1:
            raise ValueError(f"n_hypotheses must be >= 1, got {n_hypotheses}")
        self.proposal, self.feature, self.fusion, self.pooling = proposal, feature, fusion, pooling
        self.n_hypotheses = int(n_hypotheses)
        self.search = {
            "w_full": float(w_full),
            "w_opr": float(w_opr),
            "squared": bool(squared),
            "distance": distance,
        }
        self.rank_method = rank_method
        self.batch_images, self.cache_features = int(batch_images), bool(cache_features)
        self.progress = progress
        self.database: FeatureDatabase | None = None
        self.map_from_cache = False

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        self.database, self.map_from_cache = prepare_map_index(
            bench,
            self.proposal,
            self.feature,
            context,
            use_cache=self.cache_features,
            batch_images=self.batch_images,
            progress=self.progress,
        )

    def predict(self, query: Query) -> Prediction:
        if self.database is None:
            raise RuntimeError("prepare() first")
        dev = self.database.feats.device
        h, w = query.image.shape[-2:]
        t0 = time.perf_counter()
        boxes = self.proposal(w, h).to(dev)  # one set of OPRs for the crops and for the fusion
        feats = encode_batch(query.image[None].to(dev), self.proposal, self.feature, boxes)[0]
        t1 = time.perf_counter()
        db = self.database.subset(query.database_ids.to(dev))
        gt = (
            None if query.gt_reference_id is None else [int(query.gt_reference_id)]
        )  # GT viewpoint: the single hypothesis
        found = lcd_search(feats, db, self.n_hypotheses, hypothesis_ids=gt, **self.search)
        t2 = time.perf_counter()
        ranks = icd_ranks(found, self.rank_method)  # reuses LCD's distances
        loc = self.pooling(self.fusion(boxes, ranks, h, w, worst_rank=db.num_entries))
        t3 = time.perf_counter()
        return Prediction(
            loc=loc.float().cpu(),
            hypothesis_ids=found.hypothesis_ids.cpu(),
            hypothesis_scores=found.hypothesis_scores.cpu(),
            timings={"features": t1 - t0, "lcd": t2 - t1, "icd": t3 - t2},
        )
