"""Where trained models live: ``<cache>/models/<model>/<key>/``, keyed by a hash of what made them.

The key covers the benchmark's content (sha256 of its ``annotations.json``, which for a synthetic
benchmark includes the generator's config hash), the model's config, the Trainer settings that change
weights and the seed, so ``eval`` finds the model ``train`` made for the same benchmark and config,
and retrains nothing else. A folder holds a complete model exactly when it has a ``manifest.json``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lcdicd_zoo.data.format_v1 import ANNOTATIONS_FILE, Benchmark
from lcdicd_zoo.data.source import default_cache_dir

MANIFEST = "manifest.json"


def benchmark_fingerprint(bench: Benchmark) -> str:
    return hashlib.sha256((bench.root / ANNOTATIONS_FILE).read_bytes()).hexdigest()[:16]


def config_key(payload: Mapping[str, Any]) -> str:
    canonical = json.dumps(payload, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(canonical.encode()).hexdigest()[:16]


def cache_root(cache_dir: str | Path | None = None) -> Path:
    """The cache root: ``cache_dir`` if given, else ``$LCDICD_ZOO_CACHE`` or ``~/.cache/lcdicd_zoo``."""
    return Path(cache_dir).expanduser() if cache_dir else default_cache_dir()


@dataclass(frozen=True)
class CacheEntry:
    """One model's cache folder and the payload its key hashes."""

    folder: Path
    payload: dict[str, Any]

    @property
    def key(self) -> str:
        return self.folder.name


def read_manifest(folder: Path) -> dict[str, Any] | None:
    path = folder / MANIFEST
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None


def write_manifest(folder: Path, manifest: Mapping[str, Any]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / MANIFEST
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(manifest, indent=1, default=str) + "\n", encoding="utf-8")
    tmp.replace(path)  # the manifest is written last: a folder with one holds a complete model
    return path


def publish(tmp: Path, folder: Path, manifest: Mapping[str, Any], run_dir: Path) -> Path:
    """Finish a model exported into ``tmp``: manifest last, then move it to ``folder`` (the cache entry)."""
    write_manifest(tmp, manifest)
    shutil.rmtree(folder, ignore_errors=True)
    tmp.rename(folder)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "exported_to.txt").write_text(f"{folder}\n", encoding="utf-8")
    return folder
