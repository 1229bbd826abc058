"""The cache cannot lie: keys cover the benchmark's images, and a damaged entry is rebuilt (or refused),
never used; killed runs' temporaries are cleaned. The entries of all three kinds (benchmarks, models,
map features) are verified by lcdicd_zoo.store (tests/test_store.py); here through their real users."""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import write_small_benchmark
from helpers import compose
from hydra.utils import instantiate

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.content import content_digest
from lcdicd_zoo.data.format_v1 import load_benchmark, write_image
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.errors import CacheError
from lcdicd_zoo.features.thumbnail import ThumbnailFeature
from lcdicd_zoo.fusion.pooling import MinPooling
from lcdicd_zoo.fusion.rank_fusion import HarmonicFusion
from lcdicd_zoo.models.lcdicd.detector import LCDICDDetector
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.training import find_or_fit


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_the_content_digest_covers_annotations_and_every_image(tmp_path: Path) -> None:
    """digest = sha256 of the JSON list of sorted [file name, sha256] pairs (annotations.json and the 6
    images), first 16 hex digits; changing one image's pixels changes it, with the same annotations."""
    root = tmp_path / "b"
    data = write_small_benchmark(root)
    names = sorted(["annotations.json", *(im["file_name"] for im in data["images"])])
    canonical = json.dumps([[n, _sha(root / n)] for n in names], separators=(",", ":"))
    want = hashlib.sha256(canonical.encode()).hexdigest()[:16]
    assert content_digest(load_benchmark(root), tmp_path / "cache") == want
    write_image(root / "img/map_2.png", np.zeros((30, 40, 3), np.uint8))  # same size, other pixels
    assert (root / "annotations.json").read_bytes() == json.dumps(data).encode()
    assert content_digest(load_benchmark(root), tmp_path / "cache") != want


def _detector() -> LCDICDDetector:
    return LCDICDDetector(
        Grid5Proposals(), ThumbnailFeature((8, 8)), HarmonicFusion(), MinPooling(), progress=False
    )


def test_replacing_the_images_of_a_folder_benchmark_re_encodes_the_map(tmp_path: Path) -> None:
    """The issue's case: same annotations.json, other images -> not "map features from cache"."""
    root = tmp_path / "b"
    write_small_benchmark(root)
    ctx = RunContext(cache_dir=str(tmp_path / "cache"))
    first = _detector()
    first.prepare(load_benchmark(root), ctx)
    again = _detector()
    again.prepare(load_benchmark(root), ctx)
    assert not first.map_from_cache and again.map_from_cache
    write_small_benchmark(root, seed=1)  # every image redrawn; the JSON is the same
    replaced = _detector()
    replaced.prepare(load_benchmark(root), ctx)
    assert not replaced.map_from_cache
    assert not torch.equal(replaced.database.feats, first.database.feats)
    assert len(list((tmp_path / "cache" / "features").glob("map-*/features.pt"))) == 2


SMALL = ["generic_ae.module.net.channels=[8,8]", "generic_ae.module.net.input_size=[32,32]",
         "generic_ae.max_epochs=2", "generic_ae.batch_size=8"]  # fmt: skip


def test_a_damaged_model_is_rebuilt_with_the_same_weights_or_refused(
    tiny_benchmark, tmp_path: Path, caplog
) -> None:
    model = instantiate(compose("train", SMALL).generic_ae)
    trainer = {**to_plain(compose("train").trainer), "enable_progress_bar": False}
    ctx = RunContext(trainer=trainer, cache_dir=str(tmp_path / "cache"), work_dir=tmp_path / "w")
    folder = find_or_fit(model, tiny_benchmark, ctx)
    good = (folder / "model.pt").read_bytes()
    data = bytearray(good)
    data[len(data) // 2 : len(data) // 2 + 64] = bytes(
        64
    )  # 64 flipped bytes: exit 0 and wrong numbers, before
    (folder / "model.pt").write_bytes(bytes(data))
    with pytest.raises(CacheError, match=r"is damaged \(model.pt: content differs from the manifest"):
        find_or_fit(model, tiny_benchmark, replace(ctx, on_mismatch="refuse"))
    assert (folder / "model.pt").read_bytes() == bytes(data)  # refused: not touched
    with caplog.at_level(logging.WARNING):
        assert find_or_fit(model, tiny_benchmark, ctx) == folder
    assert (folder / "model.pt").read_bytes() == good  # retrained, seeded and deterministic: the same bytes
    assert any("is damaged (model.pt: content differs" in r.getMessage() for r in caplog.records)


def test_a_damaged_synthetic_benchmark_is_regenerated_and_killed_generations_are_cleaned(
    tmp_path: Path, caplog
) -> None:
    data_cfg = compose("eval", ["data=synthetic_tiny", f"data.cache_dir={tmp_path}"]).data
    bench, report = load_from_config(data_cfg)
    assert report.generated
    root = bench.root
    stale = root.with_name(f"{root.name}.tmp-4242")  # what a generation killed before this release left
    (stale / "images").mkdir(parents=True)
    image = sorted((root / "images").rglob("*.png"))[3]
    good = image.read_bytes()
    image.write_bytes(good[:-10])  # truncated
    with pytest.raises(
        CacheError, match=rf"{root.name} is damaged \({image.relative_to(root)}: {len(good) - 10} bytes"
    ):
        load_from_config(data_cfg, on_mismatch="refuse")
    with caplog.at_level(logging.INFO):
        bench2, report2 = load_from_config(data_cfg)
    assert report2.generated and image.read_bytes() == good and bench2 == bench
    assert not stale.exists() and sorted(p.name for p in root.parent.iterdir()) == [".locks", root.name]
    assert any("is damaged" in r.getMessage() and "rebuilding the synthetic benchmark" in r.getMessage()
               for r in caplog.records)  # fmt: skip
    assert not load_from_config(data_cfg)[1].generated  # and then it is used as it is
