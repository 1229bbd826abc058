"""The map's bag-of-local-features: every map image's OPR features, computed once and cached on disk.

Cache file: ``<cache>/features/<key>.pt`` with ``ids`` (M,) and ``feats`` (M, n, D) float32, where the
key hashes the benchmark's content, the extractor's fingerprint (config and weights) and the
proposal method's config (:func:`lcdicd_zoo.configs.fingerprint`), so a second ``eval`` does not
re-encode the map and any change re-encodes it.
"""

from __future__ import annotations

import logging
import time
from collections import defaultdict
from collections.abc import Callable, Sequence
from pathlib import Path

import torch
from tqdm.auto import tqdm

from lcdicd_zoo.configs import fingerprint
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.proposals.grid import crop_boxes
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.training.cache import benchmark_fingerprint, cache_root, config_key

log = logging.getLogger(__name__)

Proposal = Callable[[int, int], torch.Tensor]


@torch.no_grad()
def encode_batch(
    images: torch.Tensor, proposal: Proposal, extractor: FeatureExtractor, boxes: torch.Tensor | None = None
) -> torch.Tensor:
    """(B, 3, H, W) images of one size -> (B, n, D) features of their n OPR crops, one forward pass.

    ``boxes``: the proposal's (n, 4) boxes for this size when the caller already has them.
    """
    b, _, h, w = images.shape
    boxes = (proposal(w, h) if boxes is None else boxes).to(images.device)
    crops = crop_boxes(images, boxes, extractor.input_size)
    return extractor(crops).reshape(b, boxes.shape[0], -1)


def encode_images(
    bench: Benchmark,
    ids: Sequence[int],
    proposal: Proposal,
    extractor: FeatureExtractor,
    *,
    batch_images: int = 16,
    device: str = "cpu",
    progress: bool = True,
) -> FeatureDatabase:
    """Features of the images ``ids`` (grouped by size, batched), as a database in ascending id order."""
    ids = sorted(int(i) for i in ids)
    by_size: dict[tuple[int, int], list[int]] = defaultdict(list)
    for i in ids:
        rec = bench.image(i)
        by_size[(rec.height, rec.width)].append(i)
    feats: dict[int, torch.Tensor] = {}
    bar = tqdm(total=len(ids), desc="encode map", unit="img", disable=not progress, leave=False)
    for group in by_size.values():
        for start in range(0, len(group), batch_images):
            chunk = group[start : start + batch_images]
            images = torch.stack([to_tensor(bench.load_image(i)) for i in chunk]).to(device)
            for i, f in zip(chunk, encode_batch(images, proposal, extractor).cpu(), strict=True):
                feats[i] = f
            bar.update(len(chunk))
    bar.close()
    n_parts = {f.shape[0] for f in feats.values()}
    if len(n_parts) != 1:
        raise ValueError(f"the proposal method gave different part counts per image size: {sorted(n_parts)}")
    return FeatureDatabase(torch.tensor(ids, dtype=torch.long), torch.stack([feats[i] for i in ids]).float())


def map_cache_path(
    bench: Benchmark, proposal: Proposal, extractor: FeatureExtractor, cache_dir: str | None
) -> Path:
    key = config_key(
        {
            "benchmark": benchmark_fingerprint(bench),
            "feature": extractor.fingerprint(),
            "proposal": fingerprint(proposal),
        }
    )
    return cache_root(cache_dir) / "features" / f"map-{key}.pt"


def map_database(
    bench: Benchmark,
    proposal: Proposal,
    extractor: FeatureExtractor,
    *,
    cache_dir: str | None = None,
    use_cache: bool = True,
    batch_images: int = 16,
    device: str = "cpu",
    progress: bool = True,
) -> tuple[FeatureDatabase, bool]:
    """The map's feature database and whether it came from the cache."""
    path = map_cache_path(bench, proposal, extractor, cache_dir)
    map_ids = [r.id for r in bench.by_role("map")]
    if use_cache and path.is_file():
        payload = torch.load(path, weights_only=True)
        if payload["ids"].tolist() == sorted(map_ids):
            log.info("lcdicd: map features from cache %s", path)
            return FeatureDatabase(payload["ids"], payload["feats"]), True
    db = encode_images(
        bench, map_ids, proposal, extractor, batch_images=batch_images, device=device, progress=progress
    )
    if use_cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        torch.save({"ids": db.ids, "feats": db.feats}, tmp)
        tmp.replace(path)
        log.info("lcdicd: map features cached in %s", path)
    return db, False


def prepare_map_index(
    bench: Benchmark,
    proposal: Proposal,
    extractor: FeatureExtractor,
    context: RunContext,
    *,
    use_cache: bool = True,
    batch_images: int = 16,
    progress: bool = True,
    owner: str = "lcdicd",
) -> tuple[FeatureDatabase, bool]:
    """Prepare ``extractor`` (find or train its weights) and load or encode the map's features onto the
    run's device: (database, whether it came from the cache). ``owner`` names the caller in the log."""
    extractor.prepare(bench, context)
    extractor.to(context.device)
    t0 = time.perf_counter()
    database, from_cache = map_database(
        bench,
        proposal,
        extractor,
        cache_dir=context.cache_dir,
        use_cache=use_cache,
        batch_images=batch_images,
        device=context.device,
        progress=progress,
    )
    log.info(
        "%s: map of %d images x %d parts x %d-d features (%s, %.1f s)",
        owner,
        database.num_images,
        database.num_parts,
        database.feats.shape[-1],
        "cache" if from_cache else "encoded",
        time.perf_counter() - t0,
    )
    return FeatureDatabase(database.ids, database.feats.to(context.device)), from_cache
