"""``method=patch_knn``: PatchCore-style — LoC = distance of each query patch to its nearest bank patch.

``source=map`` (PatchCore as published): at ``prepare`` the patches of every map image, a seeded
random subset of each (``max_candidates`` in all), then the greedy coreset of ``bank_size`` patches; no
reference is used (``retrieves`` is False). ``source=reference``: the bank is every patch of the
query's best ``retrieval.top`` references (the shared retrieval step; the GT reference in the GT-viewpoint
setting) — the union of banks is min-pooling over the references. The patch distance map is resized
bilinearly to the query and Gaussian-smoothed (``sigma`` px, PatchCore's σ = 4). PatchCore's
re-weighting of the image score is not used: this is a pixel map. An empty bank gives LoC 0
everywhere (logged).
"""

from __future__ import annotations

import logging
import time
import typing
from collections import defaultdict
from typing import Literal

import torch
import torch.nn.functional as F
from torch import Tensor
from tqdm.auto import tqdm

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.features.base import FeatureExtractor, require_feature_map
from lcdicd_zoo.markers import Batch, Count, Dim, PositiveInt, Seed, Weight
from lcdicd_zoo.models.differencing.filters import masked_blur
from lcdicd_zoo.models.patch_knn.torch_model import greedy_coreset, nearest_distance, patch_features
from lcdicd_zoo.retrieval.reference import ReferenceRetrieval, load_reference

log = logging.getLogger(__name__)

Source = Literal["map", "reference"]
SOURCES = typing.get_args(Source)


class PatchKNNDetector(ChangeDetector):
    """Nearest-bank-patch distance of every query patch, from a map coreset or the references."""

    def __init__(
        self,
        backbone: FeatureExtractor,
        source: Source = "map",
        bank_size: Count = 4096,
        max_candidates: Count = 100_000,
        projection_dim: Dim | None = 128,
        neighbourhood: PositiveInt = 3,
        sigma: Weight = 4.0,
        retrieval: ReferenceRetrieval | None = None,
        batch_images: Batch = 16,
        seed: Seed = 0,
        progress: bool = True,
    ) -> None:
        if source not in SOURCES:
            raise ConfigError(f"method.patch_knn.source must be one of {SOURCES}, got {source!r}")
        if source == "reference" and retrieval is None:
            raise ConfigError("method.patch_knn.source=reference needs method.patch_knn.retrieval")
        require_feature_map(backbone, "method patch_knn")
        self.backbone, self.source, self.retrieval = backbone, source, retrieval
        self.retrieves = source == "reference"
        self.swaps = source == "reference"  # a map bank holds the swapped query itself
        self.bank_size, self.max_candidates = int(bank_size), int(max_candidates)
        self.projection_dim = None if projection_dim is None else int(projection_dim)
        self.neighbourhood, self.sigma = int(neighbourhood), float(sigma)
        self.batch_images, self.seed, self.progress = int(batch_images), int(seed), progress
        self.bank: Tensor | None = None
        self.bench: Benchmark | None = None

    def patches(self, images: Tensor) -> tuple[Tensor, tuple[int, int]]:
        """(B, 3, H, W) -> ((B, h·w, C) aggregated patch features, the feature grid (h, w))."""
        maps = self.backbone.feature_map(images.to(self.device))
        return patch_features(maps, self.neighbourhood), (int(maps.shape[-2]), int(maps.shape[-1]))

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        self.bench, self.device = bench, context.device
        self.backbone.prepare(bench, context)
        self.backbone.to(context.device)
        if self.retrieval is not None and self.source == "reference":
            self.retrieval.prepare(bench, context)
            return
        t0 = time.perf_counter()
        self.bank = self.map_bank(bench)
        log.info(
            "patch_knn: bank of %d patches x %d-d from %d map images (%.1f s)",
            self.bank.shape[0],
            self.bank.shape[1] if self.bank.ndim == 2 else 0,
            len(bench.by_role("map")),
            time.perf_counter() - t0,
        )
        if self.bank.shape[0] == 0:
            log.warning(
                "patch_knn: the memory bank is empty (no map images or bank_size=0): LoC is 0 everywhere"
            )

    def map_bank(self, bench: Benchmark) -> Tensor:
        """The coreset bank of the map's patches (N, C): a seeded subset of each map image's patches
        (``ceil(max_candidates / M)`` of each of the ``M`` images, so memory stays bounded), then the
        greedy k-center coreset of them."""
        records = bench.by_role("map")
        if not records or self.bank_size <= 0:
            return torch.empty(0, 0)
        by_size: dict[tuple[int, int], list[int]] = defaultdict(list)
        for rec in records:
            by_size[(rec.height, rec.width)].append(rec.id)
        per_image = -(-self.max_candidates // len(records))
        gen = torch.Generator().manual_seed(self.seed)
        chunks = []
        bar = tqdm(
            total=len(records), desc="patch_knn bank", unit="img", disable=not self.progress, leave=False
        )
        for group in by_size.values():
            for start in range(0, len(group), self.batch_images):
                part = group[start : start + self.batch_images]
                patches = self.patches(torch.stack([to_tensor(bench.load_image(i)) for i in part]))[0].cpu()
                n = patches.shape[1]
                if n > per_image:  # one seeded subset per image, drawn in map order
                    rows = torch.stack([torch.randperm(n, generator=gen)[:per_image] for _ in part])
                    patches = torch.gather(patches, 1, rows[..., None].expand(-1, -1, patches.shape[2]))
                chunks.append(patches.flatten(0, 1))
                bar.update(len(part))
        bar.close()
        candidates = torch.cat(chunks)
        keep = greedy_coreset(candidates, self.bank_size, self.projection_dim, self.seed)
        return candidates[keep].to(self.device)

    def predict(self, query: Query) -> Prediction:
        if self.bench is None:
            raise RuntimeError("prepare() first")
        h, w = query.image.shape[-2:]
        t0 = time.perf_counter()
        ids = scores = None
        if self.source == "reference":
            ids, scores = self.retrieval.find(query)
            refs = torch.stack(
                [load_reference(self.bench, i, (h, w)) for i in ids[: self.retrieval.top].tolist()]
            )
            bank = self.patches(refs)[0].flatten(0, 1)
        else:
            bank = self.bank
        t1 = time.perf_counter()
        q, grid = self.patches(query.image[None])
        q = q[0]
        d = nearest_distance(q, bank.to(q.dtype) if bank.numel() else q.new_empty(0, q.shape[1]))
        loc = F.interpolate(d.reshape(1, 1, *grid), size=(h, w), mode="bilinear", align_corners=False)[0]
        loc = masked_blur(loc, None, self.sigma)[0] if self.sigma > 0 else loc[0]
        t2 = time.perf_counter()
        return Prediction(
            loc=loc.float().cpu(),
            hypothesis_ids=ids,
            hypothesis_scores=scores,
            timings={"bank": t1 - t0, "score": t2 - t1},
        )
