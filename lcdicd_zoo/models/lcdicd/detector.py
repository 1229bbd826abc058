"""``method=lcdicd``: the paper's method — LCD (NBNN over a bag of OPR features) reused as ICD.

Per query, one distance matrix between its OPR features and the database's serves both the LCD
search (NBNN scores, top-Y hypotheses) and ICD (each part's rank of each hypothesis's best part,
fused pixel-wise in box space and pooled over hypotheses): the map index's ``lcd`` then ``ranks``
(``index=dense``, the default: :func:`lcdicd_zoo.retrieval.lcd_search` then
:func:`lcdicd_zoo.retrieval.icd_ranks`; docs/architecture.md §6.13 for the others). Timed stages per
query: ``features`` (proposals + crops + extractor), ``lcd`` (distances + NBNN + top-Y), ``icd``
(ranks + fusion + pooling).
"""

from __future__ import annotations

import time
from typing import Any

import torch

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.fusion.pooling import fuse_and_pool
from lcdicd_zoo.models.lcdicd.map_index import encode_batch, encode_ragged, prepare_map_index
from lcdicd_zoo.proposals.base import proposal_boxes, reads_ground_truth, reads_image
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.retrieval.index import DenseIndex, MapIndex, NBNNWeights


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
        opr_weighting: str = "paper_total",
        distance: str = "exact",
        rank_method: str = "count",
        batch_images: int = 16,
        cache_features: bool = True,
        progress: bool = True,
        index: MapIndex | None = None,
    ) -> None:
        if n_hypotheses < 1:
            raise ValueError(f"n_hypotheses must be >= 1, got {n_hypotheses}")
        self.proposal, self.feature, self.fusion, self.pooling = proposal, feature, fusion, pooling
        self.n_hypotheses = int(n_hypotheses)
        # opr_weighting: how w_opr generalises to a query's part count (docs/architecture.md §6.3)
        self.weights = NBNNWeights(float(w_full), float(w_opr), bool(squared), str(opr_weighting))
        self.weights.opr(2)  # an unknown opr_weighting fails here, not at the first query
        # index=dense (the default) is the one cdist matrix per query with these two knobs
        self.index = DenseIndex(distance, rank_method) if index is None else index
        self.batch_images, self.cache_features = int(batch_images), bool(cache_features)
        self.progress = progress
        self.database: FeatureDatabase | None = None
        self._grown = None
        self.map_from_cache = False

    @property
    def reads_ground_truth(self) -> bool:  # type: ignore[override]
        """True with an oracle proposal (``gt``): the method then reads the query's annotations."""
        return reads_ground_truth(self.proposal)

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        self.bench = bench  # an oracle proposal reads the query's annotations from it
        self.database, self.map_from_cache = prepare_map_index(
            bench,
            self.proposal,
            self.feature,
            context,
            use_cache=self.cache_features,
            batch_images=self.batch_images,
            progress=self.progress,
        )
        self.index.build(self.database)
        self._grown: set[int] | None = None  # grow_map(): the ids indexed so far (None: the whole map)

    def grow_map(self, map_ids: list[int]) -> None:
        """Index only ``map_ids`` of the prepared map: new ones are ``add``-ed, in id order."""
        if self.database is None:
            raise RuntimeError("prepare() first")
        have = self._grown
        if have is None or not set(map_ids) >= have:  # the first call, or not a growing set: start over
            self.index.database, have = None, set()
        new = [i for i in map_ids if i not in have]
        if new:
            self.index.add(self.database.subset(new))
        self._grown = have | set(new)

    def predict(self, query: Query) -> Prediction:
        gt = None if query.gt_reference_id is None else [int(query.gt_reference_id)]  # GT viewpoint
        anns = self.bench.annotations_of(query.record.id) if self.reads_ground_truth else None
        return self.locate(query.image, allowed_ids=query.database_ids, hypothesis_ids=gt, annotations=anns)

    def encode(
        self, image: torch.Tensor, annotations: list | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """A (3, H, W) image in [0, 1] -> its (n, 4) OPR boxes and (n, D) part features (``annotations``:
        the image's own, read only by an oracle proposal)."""
        dev = self.index_device
        image = image.to(dev)
        boxes = proposal_boxes(self.proposal, image, annotations).to(dev)  # for the crops and the fusion
        if reads_image(self.proposal):
            return boxes, encode_ragged(image[None], [boxes], self.feature)[0]
        return boxes, encode_batch(image[None], self.proposal, self.feature, boxes)[0]

    @property
    def index_device(self) -> torch.device:
        """Where the map's features live (queries are encoded there); the CPU for an empty map."""
        db = self.index.database
        return db.feats.device if db is not None else torch.device("cpu")

    def locate(
        self,
        image: torch.Tensor,
        *,
        allowed_ids: torch.Tensor | None = None,
        hypothesis_ids: list[int] | None = None,
        n_hypotheses: int | None = None,
        annotations: list | None = None,
    ) -> Prediction:
        """LCD + ICD of one (3, H, W) image against the map index (``allowed_ids``: only those images;
        ``hypothesis_ids``: score these instead of searching); the one path of :meth:`predict` and of
        the online map (:mod:`lcdicd_zoo.online`); ``annotations``: the query's, for an oracle proposal)."""
        if self.index.database is None:
            raise RuntimeError("prepare() first")
        h, w = image.shape[-2:]
        t0 = time.perf_counter()
        boxes, feats = self.encode(image, annotations)
        t1 = time.perf_counter()
        allowed = None if allowed_ids is None else allowed_ids.to(feats.device)
        found = self.index.lcd(
            feats,
            n_hypotheses or self.n_hypotheses,
            self.weights,
            allowed_ids=allowed,
            hypothesis_ids=hypothesis_ids,
        )
        t2 = time.perf_counter()
        ranks = self.index.ranks(found)  # reuses LCD's distances (or kNN lists)
        # fused and pooled on the query's box grid, then one gather to pixels (docs/architecture.md §6.6)
        loc = fuse_and_pool(
            self.fusion,
            self.pooling,
            boxes,
            ranks,
            h,
            w,
            worst_rank=found.num_entries,
            scores=found.hypothesis_scores,
        )
        t3 = time.perf_counter()
        return Prediction(
            loc=loc.float().cpu(),
            hypothesis_ids=found.hypothesis_ids.cpu(),
            hypothesis_scores=found.hypothesis_scores.cpu(),
            timings={"features": t1 - t0, "lcd": t2 - t1, "icd": t3 - t2},
        )
