"""The map's bag-of-local-features: every map image's OPR features, computed once and cached on disk.

Cache entry: ``<cache>/features/map-<key>/features.pt`` with ``ids`` (M,), ``feats`` (M, n, D)
float32 and, when part counts differ per image (a ragged map), ``valid`` (M, n) bool, where the key
hashes the benchmark's content (annotations and images), the extractor's fingerprint (config and
weights) and the proposal method's config
(:func:`lcdicd_zoo.store.keys.fingerprint`), so a second ``eval`` does not re-encode the map and any
change re-encodes it. The entry's manifest records that payload and the file's sha256; it is verified
on every load and built by one process at a time (:func:`lcdicd_zoo.store.obtain`).
"""

from __future__ import annotations

import logging
import time
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch
from tqdm.auto import tqdm

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.content import benchmark_fingerprint
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.proposals.base import prepare_proposal, proposal_boxes, reads_ground_truth, reads_image
from lcdicd_zoo.proposals.grid import crop_boxes
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.store import obtain
from lcdicd_zoo.store.keys import cache_root, config_key, fingerprint

FEATURES = "features.pt"

log = logging.getLogger(__name__)

Proposal = Any  # a proposal method (lcdicd_zoo.proposals.base) or a plain (width, height) callable


@torch.no_grad()
def encode_batch(
    images: torch.Tensor, proposal: Proposal, extractor: FeatureExtractor, boxes: torch.Tensor | None = None
) -> torch.Tensor:
    """(B, 3, H, W) images of one size -> (B, n, D) features of their n OPR crops, one forward pass.

    ``boxes``: the (n, 4) boxes shared by the batch (default: a size-only proposal's for this size).
    """
    b = images.shape[0]
    boxes = (proposal_boxes(proposal, images[0]) if boxes is None else boxes).to(images.device)
    crops = crop_boxes(images, boxes, extractor.input_size)
    return extractor(crops).reshape(b, boxes.shape[0], -1)


@torch.no_grad()
def encode_ragged(
    images: torch.Tensor, boxes: list[torch.Tensor], extractor: FeatureExtractor
) -> list[torch.Tensor]:
    """(B, 3, H, W) images of one size, a list of B ``(n_b, 4)`` box sets -> B ``(n_b, D)`` features,
    one crop call and one forward pass."""
    feats = extractor(crop_boxes(images, [b.to(images.device) for b in boxes], extractor.input_size))
    return list(feats.reshape(feats.shape[0], -1).split([b.shape[0] for b in boxes]))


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
    """Features of the images ``ids`` (grouped by size, batched), as a database in ascending id order.

    A size-only proposal crops each batch with one box set; an image-reading one (``regions``, ``gt``:
    the image's own annotations) gets each image's boxes, so the database may be ragged.
    """
    ids = sorted(int(i) for i in ids)
    by_size: dict[tuple[int, int], list[int]] = defaultdict(list)
    for i in ids:
        rec = bench.image(i)
        by_size[(rec.height, rec.width)].append(i)
    per_image, oracle = reads_image(proposal), reads_ground_truth(proposal)
    feats: dict[int, torch.Tensor] = {}
    bar = tqdm(total=len(ids), desc="encode map", unit="img", disable=not progress, leave=False)
    for group in by_size.values():
        for start in range(0, len(group), batch_images):
            chunk = group[start : start + batch_images]
            images = torch.stack([to_tensor(bench.load_image(i)) for i in chunk]).to(device)
            if per_image:
                boxes = [
                    proposal_boxes(proposal, im, bench.annotations_of(i) if oracle else None)
                    for i, im in zip(chunk, images, strict=True)
                ]
                encoded = encode_ragged(images, boxes, extractor)
            else:
                encoded = list(encode_batch(images, proposal, extractor, proposal_boxes(proposal, images[0])))
            for i, f in zip(chunk, encoded, strict=True):
                feats[i] = f.cpu().float()
            bar.update(len(chunk))
    bar.close()
    return FeatureDatabase.from_parts(ids, [feats[i] for i in ids])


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
        data = {"ids": db.ids, "feats": db.feats}
        if db.valid is not None:  # a ragged map: which part slots are real
            data["valid"] = db.valid
        torch.save(data, tmp / FEATURES)
        encoded.append(db)
        return {"kind": "map_features", "n_images": db.num_images, "n_parts": db.num_parts}

    obtain(entry, build, expected={"key": payload}, on_mismatch=on_mismatch, what="map features")
    if encoded:
        log.info("lcdicd: map features cached in %s", entry)
        return encoded[0], False
    try:
        data = torch.load(entry / FEATURES, weights_only=True)
        db = FeatureDatabase(data["ids"], data["feats"], data.get("valid"))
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
    """Prepare ``proposal`` and ``extractor`` (find or train their weights) and load or encode the map's
    features onto the run's device: (database, whether it came from the cache). ``owner`` names the
    caller in the log."""
    for part in (proposal, extractor):  # what a learned part trains on: refused before any part trains
        check = getattr(part, "check_data", None)
        if callable(check) and bench is not None:
            check(bench)
    prepare_proposal(proposal, bench, context)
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
        "%s: map of %d images x %d parts (%d in all) x %d-d features (%s, %.1f s)",
        owner,
        database.num_images,
        database.num_parts,
        database.num_entries,
        database.feats.shape[-1],
        "cache" if from_cache else "encoded",
        time.perf_counter() - t0,
    )
    valid = None if database.valid is None else database.valid.to(context.device)
    return FeatureDatabase(database.ids, database.feats.to(context.device), valid), from_cache
