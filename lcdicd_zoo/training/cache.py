"""Where trained models live: ``<cache>/models/<model>/<key>/``, keyed by a hash of what made them.

The key covers the benchmark's content (:func:`lcdicd_zoo.data.content.content_digest`: its
``annotations.json`` and every image file), the model's config, the Trainer settings that change
weights and the seed, so ``eval`` finds the model ``train`` made for the same benchmark and config,
and retrains nothing else. The entry's ``manifest.json`` records that payload and the sha256 of every
exported file; :mod:`lcdicd_zoo.store` verifies both on every load (docs/architecture.md §9).
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lcdicd_zoo.data.content import content_digest
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.source import default_cache_dir
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.store import read_manifest, verify_entry
from lcdicd_zoo.store.entry import DamagedManifest

log = logging.getLogger(__name__)

__all__ = ["CacheEntry", "benchmark_fingerprint", "cache_root", "check_given", "config_key", "read_manifest"]


def cache_root(cache_dir: str | Path | None = None) -> Path:
    """The cache root: ``cache_dir`` if given, else ``$LCDICD_ZOO_CACHE`` or ``~/.cache/lcdicd_zoo``."""
    return Path(cache_dir).expanduser() if cache_dir else default_cache_dir()


def benchmark_fingerprint(bench: Benchmark, cache_dir: str | Path | None = None) -> str:
    """The benchmark's content hash (annotations and images), with its stat index under the cache."""
    return content_digest(bench, cache_root(cache_dir))


def config_key(payload: Mapping[str, Any]) -> str:
    canonical = json.dumps(payload, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(canonical.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class CacheEntry:
    """One model's cache folder and the payload its key hashes."""

    folder: Path
    payload: dict[str, Any]

    @property
    def key(self) -> str:
        return self.folder.name

    @property
    def partial(self) -> Path:
        """Lightning checkpoints of an unfinished fit of this entry: a rerun resumes from them."""
        return self.folder.with_name(self.folder.name + ".partial")


def check_given(folder: Path, key: str) -> dict[str, Any]:
    """The manifest of a folder the user named (``<model>.checkpoint``), verified; UserError if unusable."""
    try:
        manifest = read_manifest(folder)
    except DamagedManifest as exc:
        raise UserError(f"{key}={folder}: {exc}") from exc
    if manifest is None:
        raise UserError(f"{key}={folder}: no manifest.json there (not an exported model)")
    if "files" not in manifest:
        log.warning("%s=%s: exported before file hashes were recorded; not verified", key, folder)
        return manifest
    verdict = verify_entry(folder)
    if not verdict.ok:
        raise UserError(f"{key}={folder}: damaged ({verdict.reason})")
    return manifest
