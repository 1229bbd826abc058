"""``method=lcdicd``: the paper's method — LCD (NBNN over a bag of OPR features) reused as ICD.

Per query, one distance matrix between its OPR features and the database's serves both the LCD
search (NBNN scores, top-Y hypotheses) and ICD (each part's rank of each hypothesis's best part,
fused pixel-wise in box space and pooled over hypotheses): the map index's ``lcd`` then ``ranks``
(``index=dense``, the default: :func:`lcdicd_zoo.retrieval.lcd_search` then
:func:`lcdicd_zoo.retrieval.icd_ranks`; docs/architecture.md §6.13 for the others). Timed stages per
query: ``features`` (proposals + crops + extractor), ``lcd`` (distances + NBNN + top-Y), ``icd``
(ranks + fusion + pooling), and with ``reference_parts`` on, ``reference`` (part matching, the
homographies, the query crops at the warped reference boxes and their ranks).
"""

from __future__ import annotations

import logging
import time
from typing import Any

import torch

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.fusion.pixel_cue import cell_distances, paste_cells
from lcdicd_zoo.fusion.pooling import fuse_and_pool, fuse_and_pool_each
from lcdicd_zoo.markers import Batch, Count, Weight
from lcdicd_zoo.proposals.base import proposal_boxes, reads_ground_truth, reads_image
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.retrieval.index import DenseIndex, Found, MapIndex, NBNNWeights
from lcdicd_zoo.retrieval.map_index import encode_batch, encode_ragged, prepare_map_index
from lcdicd_zoo.retrieval.nbnn import Distance, OprWeighting
from lcdicd_zoo.retrieval.ranks import RankMethod
from lcdicd_zoo.retrieval.reference_parts import (
    ReferenceParts,
    map_boxes,
    mutual_matches,
    part_homography,
    reference_part_ranks,
    warp_boxes,
)

log = logging.getLogger(__name__)


class LCDICDDetector(ChangeDetector):
    """Composes a proposal method, a feature extractor, a rank-fusion rule and a hypothesis pooling."""

    retrieves = True

    def __init__(
        self,
        proposal: Any,
        feature: FeatureExtractor,
        fusion: Any,
        pooling: Any,
        n_hypotheses: Count = 10,
        w_full: Weight = 1.0,
        w_opr: Weight = 1.0 / 20,
        squared: bool = False,
        opr_weighting: OprWeighting = "paper_total",
        distance: Distance = "exact",
        rank_method: RankMethod = "count",
        batch_images: Batch = 16,
        cache_features: bool = True,
        progress: bool = True,
        index: MapIndex | None = None,
        reference_parts: ReferenceParts | None = None,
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
        # None (the paper's): the query's boxes only, shared by every hypothesis (docs/architecture.md §6.15)
        self.reference_parts = reference_parts
        self.map_boxes: dict[int, torch.Tensor] = {}
        # fusion=*_cells (docs/architecture.md §6.16) reads the feature's (C, h, w) cells
        self.cell_cue = hasattr(fusion, "sharpen")
        if self.cell_cue and getattr(feature, "cell_layout", None) is None:
            raise ValueError(
                f"fusion {type(fusion).__name__} needs a feature with a cell layout (generic_ae, thumbnail); "
                f"{type(feature).__name__} has none"
            )
        # homographies from parts, identity fallbacks, and why (few_matches / ransac / implausible)
        self.alignment_counts = {"parts": 0, "identity": 0, "few_matches": 0, "ransac": 0, "implausible": 0}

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
        if self.reference_parts is not None:
            self.map_boxes = map_boxes(
                bench,
                self.proposal,
                cache_dir=context.cache_dir,
                use_cache=self.cache_features,
                device=context.device,
                on_mismatch=context.on_mismatch,
            )
            counts = self.database.counts.tolist()
            for i, c in zip(self.database.ids.tolist(), counts, strict=True):
                if self.map_boxes[i].shape[0] != c:
                    raise UserError(f"map image {i}: {self.map_boxes[i].shape[0]} cached boxes, {c} features")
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
        if self.reference_parts is not None:
            return self._locate_with_reference(image, boxes, feats, found, allowed, (t0, t1, t2))
        ranks = self.index.ranks(found)  # reuses LCD's distances (or kNN lists)
        if self.cell_cue:  # per pixel: the box rule's maps sharpened by the matched parts' cells
            matched = self._matched(feats, found.hypothesis_ids)
            cue = paste_cells(boxes, cell_distances(feats, matched, self.feature.cell_layout), h, w)
            maps = self.fusion.sharpen(self.fusion(boxes, ranks, h, w, worst_rank=found.num_entries), cue)
            loc = self.pooling(maps, found.hypothesis_scores)
            return self._prediction(
                loc, found, {"features": t1 - t0, "lcd": t2 - t1, "icd": time.perf_counter() - t2}
            )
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
        return self._prediction(loc, found, {"features": t1 - t0, "lcd": t2 - t1, "icd": t3 - t2})

    def reference_boxes(
        self, image: torch.Tensor, boxes: torch.Tensor, feats: torch.Tensor, hypothesis_ids: list[int]
    ) -> list[tuple[torch.Tensor, torch.Tensor]]:
        """Each hypothesis's reference parts in the query's frame: per id, the (m, 4) warped boxes kept
        and the (m,) slots of the reference parts they came from (part 0, the full image, never)."""
        rp = self.reference_parts
        assert rp is not None
        h, w = image.shape[-2:]
        db = self.index.database
        rows = db.rows_of(hypothesis_ids)
        ref = [self.map_boxes[int(i)].to(boxes.device) for i in hypothesis_ids]
        if rp.alignment == "parts":
            matches = mutual_matches(feats, db.feats[rows], db.mask[rows])
        out = []
        for y, ref_boxes in enumerate(ref):  # one homography per hypothesis (Y OpenCV calls)
            hom = None
            if rp.alignment == "parts":
                hom, why = part_homography(boxes, ref_boxes, matches[y], w, h, rp)
                self.alignment_counts["parts" if hom is not None else "identity"] += 1
                if hom is None:
                    self.alignment_counts[why] += 1
                    if self.alignment_counts["identity"] <= 5:
                        log.warning(
                            "lcdicd: no homography from the parts of map image %d (%s; identity used)",
                            int(hypothesis_ids[y]),
                            why,
                        )
            warped, keep = warp_boxes(ref_boxes[1:], hom, w, h, rp.min_side)
            slots = torch.nonzero(keep).flatten() + 1
            out.append((warped[keep], slots))
        return out

    def _locate_with_reference(
        self,
        image: torch.Tensor,
        boxes: torch.Tensor,
        feats: torch.Tensor,
        found: Found,
        allowed: torch.Tensor | None,
        times: tuple[float, float, float],
    ) -> Prediction:
        """:meth:`locate` with reference-side parts: the per-hypothesis fusion path (§6.15)."""
        t0, t1, t2 = times
        h, w = image.shape[-2:]
        ranks = self.index.ranks(found)  # (Y, n_q), as without reference parts
        ids = found.hypothesis_ids.tolist()
        top = ids[: self.reference_parts.top or len(ids)]
        t3 = time.perf_counter()
        parts = self.reference_boxes(image, boxes, feats, top)
        all_boxes = torch.cat([b for b, _ in parts])
        db = self.index.database
        db = db if allowed is None else db.subset(allowed)
        if db.num_entries != found.num_entries:  # the rank lists must be the index's
            raise RuntimeError(
                f"reference ranks over {db.num_entries} entries, the index's over {found.num_entries}"
            )
        if all_boxes.shape[0]:
            crop_feats = encode_ragged(image[None].to(boxes.device), [all_boxes], self.feature)[0]
            rows = db.rows_of(top).repeat_interleave(
                torch.tensor([b.shape[0] for b, _ in parts], device=db.ids.device)
            )
            slots = torch.cat([s for _, s in parts])
            ref_ranks = reference_part_ranks(
                crop_feats, db, rows.to(crop_feats.device), slots.to(crop_feats.device)
            )
        else:
            ref_ranks = ranks.new_zeros(0)
        per_hyp = ref_ranks.split([b.shape[0] for b, _ in parts])
        box_sets = [torch.cat([boxes, b]) for b, _ in parts] + [boxes] * (len(ids) - len(top))
        rank_sets = [torch.cat([ranks[y], per_hyp[y].to(ranks.dtype)]) for y in range(len(top))]
        rank_sets += [ranks[y] for y in range(len(top), len(ids))]
        t4 = time.perf_counter()
        if self.cell_cue:  # the cue over each hypothesis's own boxes: query parts, then reference parts
            matched = self._matched(feats, found.hypothesis_ids)
            layout = self.feature.cell_layout
            crop_parts = crop_feats.split([b.shape[0] for b, _ in parts]) if all_boxes.shape[0] else None
            maps, cues = [], []
            for y, (b, r) in enumerate(zip(box_sets, rank_sets, strict=True)):
                side, match = feats, matched[y]
                if y < len(top) and crop_parts is not None:
                    side = torch.cat([feats, crop_parts[y]])
                    match = torch.cat(
                        [match, db.feats[rows.split([x.shape[0] for x, _ in parts])[y], parts[y][1]]]
                    )
                maps.append(self.fusion(b, r.reshape(1, -1), h, w, worst_rank=found.num_entries)[0])
                cues.append(paste_cells(b, cell_distances(side, match[None], layout), h, w)[0])
            loc = self.pooling(
                self.fusion.sharpen(torch.stack(maps), torch.stack(cues)), found.hypothesis_scores
            )
        else:
            loc = fuse_and_pool_each(
                self.fusion,
                self.pooling,
                box_sets,
                rank_sets,
                h,
                w,
                worst_rank=found.num_entries,
                scores=found.hypothesis_scores,
            )
        t5 = time.perf_counter()
        timings = {"features": t1 - t0, "lcd": t2 - t1, "reference": t4 - t3, "icd": (t3 - t2) + (t5 - t4)}
        return self._prediction(loc, found, timings)

    def _matched(self, feats: torch.Tensor, hypothesis_ids: torch.Tensor) -> torch.Tensor:
        """(n_q, D) query parts -> (Y, n_q, D): each part's nearest real part of each hypothesis (the
        part its rank counts; ties: the lowest slot), on exact L2."""
        db = self.index.database
        rows = db.rows_of(hypothesis_ids)
        hyp = db.feats[rows]  # (Y, n, D)
        d = torch.cdist(
            feats[None].expand(hyp.shape[0], -1, -1), hyp, compute_mode="donot_use_mm_for_euclid_dist"
        )
        d = d.masked_fill(~db.mask[rows][:, None, :], float("inf"))
        k = d.argmin(dim=2)  # (Y, n_q)
        return hyp.gather(1, k[..., None].expand(-1, -1, hyp.shape[2]))

    def _prediction(self, loc: torch.Tensor, found: Found, timings: dict[str, float]) -> Prediction:
        return Prediction(
            loc=loc.float().cpu(),
            hypothesis_ids=found.hypothesis_ids.cpu(),
            hypothesis_scores=found.hypothesis_scores.cpu(),
            timings=timings,
        )

    def diagnostics(self) -> dict[str, Any]:
        if self.reference_parts is None or self.reference_parts.alignment != "parts":
            return {}
        return {"reference_alignment": dict(self.alignment_counts)}
