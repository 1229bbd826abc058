"""``LCDICDDetector``: the paper's method — LCD (NBNN over a bag of OPR features) reused as ICD.

Per query, one distance matrix between its OPR features and the database's serves both the LCD
search (NBNN scores, top-Y hypotheses) and ICD (each part's rank of each hypothesis's best part,
fused pixel-wise in box space and pooled over hypotheses). Timed stages per query: ``features``
(proposals + crops + extractor), ``lcd`` (distances + NBNN + top-Y), ``icd`` (ranks + fusion + pooling).
"""

from __future__ import annotations

import logging
import time
from typing import Any

import lightning as L
import torch

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.methods.base import ChangeDetector, Prediction, PrepareContext, Query
from lcdicd_zoo.methods.registry import METHODS
from lcdicd_zoo.models.lcdicd.map_index import encode_batch, map_database
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.retrieval.nbnn import nbnn_scores, part_distances, top_hypotheses
from lcdicd_zoo.retrieval.ranks import part_ranks

log = logging.getLogger(__name__)


@METHODS.register("lcdicd")
class LCDICDDetector(L.LightningModule, ChangeDetector):
    """Composes a proposal method, a feature extractor, a rank-fusion rule and a hypothesis pooling."""

    name = "lcdicd"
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
        cache_dir: str | None = None,
        progress: bool = True,
    ) -> None:
        super().__init__()
        if n_hypotheses < 1:
            raise ValueError(f"n_hypotheses must be >= 1, got {n_hypotheses}")
        self.proposal, self.feature, self.fusion, self.pooling = proposal, feature, fusion, pooling
        self.n_hypotheses, self.w_full, self.w_opr = int(n_hypotheses), float(w_full), float(w_opr)
        self.squared, self.distance, self.rank_method = bool(squared), distance, rank_method
        self.batch_images, self.cache_features, self.cache_dir = (
            int(batch_images),
            bool(cache_features),
            cache_dir,
        )
        self.progress = progress
        self.database: FeatureDatabase | None = None
        self.map_from_cache = False

    # ------------------------------------------------------------------ the protocol's interface
    def prepare(self, bench: Benchmark, context: PrepareContext) -> None:
        self.feature.prepare(bench, context)
        self.feature.to(context.device)
        self.device_name = context.device
        t0 = time.perf_counter()
        self.database, self.map_from_cache = map_database(
            bench,
            self.proposal,
            self.feature,
            cache_dir=self.cache_dir,
            use_cache=self.cache_features,
            batch_images=self.batch_images,
            device=context.device,
            progress=self.progress,
        )
        log.info(
            "lcdicd: map of %d images x %d parts x %d-d features (%s, %.1f s)",
            self.database.num_images,
            self.database.num_parts,
            self.database.feats.shape[-1],
            "cache" if self.map_from_cache else "encoded",
            time.perf_counter() - t0,
        )
        self.database = FeatureDatabase(self.database.ids, self.database.feats.to(context.device))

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
        dist = part_distances(
            feats,
            db.feats,
            db.valid,
            self.squared,
            self.distance,
            db.sq_norms if self.distance == "mm" else None,
        )
        if query.gt_reference_id is None:
            rows, scores = top_hypotheses(nbnn_scores(dist, self.w_full, self.w_opr), self.n_hypotheses)
        else:  # GT viewpoint: the GT reference is the single hypothesis
            rows = db.rows_of([int(query.gt_reference_id)])
            scores = nbnn_scores(dist[:, rows], self.w_full, self.w_opr)
        t2 = time.perf_counter()
        ranks = part_ranks(dist, rows, method=self.rank_method)  # (Y, n_q), reuses LCD's distances
        loc = self.pooling(self.fusion(boxes, ranks, h, w, worst_rank=db.num_entries))
        t3 = time.perf_counter()
        return Prediction(
            loc=loc.float().cpu(),
            hypothesis_ids=db.ids[rows].cpu(),
            hypothesis_scores=scores.cpu(),
            timings={"features": t1 - t0, "lcd": t2 - t1, "icd": t3 - t2},
        )

    # ------------------------------------------------------------------ Lightning
    def transfer_batch_to_device(
        self, batch: list[Query], device: torch.device, dataloader_idx: int
    ) -> list[Query]:
        """Queries hold frozen records; ``predict`` moves their tensors to the database's device itself."""
        return batch

    def predict_step(self, batch: list[Query], batch_idx: int = 0) -> list[Prediction]:
        """A batch is a list of :class:`Query` (``DataLoader(..., collate_fn=list)``)."""
        return [self.predict(q) for q in batch]
