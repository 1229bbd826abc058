"""Where trained models live: ``<cache>/models/<kind>/<key>/``, keyed by a hash of what made them.

The key covers the benchmark's content (sha256 of its ``annotations.json``, which for a synthetic
benchmark includes the generator's config hash), the model's training config and the seed, so
``eval`` finds the model ``train`` made for the same benchmark and config, and retrains nothing else.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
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


def models_dir(cache_dir: str | Path | None = None) -> Path:
    return (Path(cache_dir).expanduser() if cache_dir else default_cache_dir()) / "models"


def artefact_dir(kind: str, payload: Mapping[str, Any], cache_dir: str | Path | None = None) -> Path:
    return models_dir(cache_dir) / kind / config_key(payload)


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
