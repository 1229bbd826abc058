"""The map's bag-of-local-features: every map image's OPR features, computed once and cached on disk.

Cache entry: ``<cache>/features/map-<key>/features.pt`` with ``ids`` (M,) and ``feats`` (M, n, D)
float32, where the key hashes the benchmark's content (annotations and images), the extractor's
fingerprint (config and weights) and the proposal method's config
(:func:`lcdicd_zoo.configs.fingerprint`), so a second ``eval`` does not re-encode the map and any
change re-encodes it. The entry's manifest records that payload and the file's sha256; it is verified
on every load and built by one process at a time (:func:`lcdicd_zoo.store.obtain`).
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
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.proposals.grid import crop_boxes
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.store import obtain
from lcdicd_zoo.training.cache import benchmark_fingerprint, cache_root, config_key

FEATURES = "features.pt"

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


def map_cache_payload(
    bench: Benchmark, proposal: Proposal, extractor: FeatureExtractor, cache_dir: str | None
) -> dict:
    """What the map's features depend on: the benchmark's content, the extractor and the proposals."""
    return {
        "benchmark": benchmark_fingerprint(bench, cache_dir),
        "feature": extractor.fingerprint(),
        "proposal": fingerprint(proposal),
    }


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
    on_mismatch: str = "rebuild",
) -> tuple[FeatureDatabase, bool]:
    """The map's feature database and whether it came from the cache."""
    map_ids = [r.id for r in bench.by_role("map")]

    def encode() -> FeatureDatabase:
        return encode_images(
            bench, map_ids, proposal, extractor, batch_images=batch_images, device=device, progress=progress
        )

    if not use_cache:
        return encode(), False
    payload = map_cache_payload(bench, proposal, extractor, cache_dir)
    entry = cache_root(cache_dir) / "features" / f"map-{config_key(payload)}"  # the key hashes the payload
    encoded: list[FeatureDatabase] = []

    def build(tmp: Path) -> dict:
        db = encode()
        torch.save({"ids": db.ids, "feats": db.feats}, tmp / FEATURES)
        encoded.append(db)
        return {"kind": "map_features", "n_images": db.num_images, "n_parts": db.num_parts}

    obtain(entry, build, expected={"key": payload}, on_mismatch=on_mismatch, what="map features")
    if encoded:
        log.info("lcdicd: map features cached in %s", entry)
        return encoded[0], False
    try:
        data = torch.load(entry / FEATURES, weights_only=True)
        db = FeatureDatabase(data["ids"], data["feats"])
    except Exception as exc:  # noqa: BLE001 - verified bytes that do not load: report the file
        name = type(exc).__name__
        raise UserError(f"{entry / FEATURES}: not a readable map-feature file ({name})") from exc
    if db.ids.tolist() != sorted(map_ids):
        raise UserError(f"{entry / FEATURES}: holds other map images than this benchmark's")
    log.info("lcdicd: map features from cache %s", entry)
    return db, True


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
        on_mismatch=context.on_mismatch,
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
