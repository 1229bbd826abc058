"""Where trained models live: ``<cache>/models/<kind>/<key>/``, keyed by a hash of what made them.

The key covers the benchmark's content (sha256 of its ``annotations.json``, which for a synthetic
benchmark includes the generator's config hash), the model's training config and the seed, so
``eval`` finds the model ``train`` made for the same benchmark and config, and retrains nothing else.
"""

from __future__ import annotations

import hashlib
import json
import logging
import shutil
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from lcdicd_zoo.data.format_v1 import ANNOTATIONS_FILE, Benchmark
from lcdicd_zoo.data.source import default_cache_dir
from lcdicd_zoo.errors import UserError

log = logging.getLogger(__name__)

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


def publish(tmp: Path, folder: Path, manifest: Mapping[str, Any], run_dir: Path) -> Path:
    """Finish a model exported into ``tmp``: manifest last, then move it to ``folder`` (the cache entry)."""
    write_manifest(tmp, manifest)
    shutil.rmtree(folder, ignore_errors=True)
    tmp.rename(folder)
    (run_dir / "exported_to.txt").write_text(f"{folder}\n", encoding="utf-8")
    return folder


def find_or_train(
    what: str, folder: Path, train: Callable[[], Path | None], *, train_missing: bool, command: str
) -> Path:
    """The cache entry ``folder`` if complete; else train it now (logged), or fail naming ``command``."""
    if read_manifest(folder) is not None:
        return folder
    if not train_missing:
        raise UserError(
            f"no {what} trained for this benchmark and config (looked in {folder}); run `{command}` with "
            "the same data and model overrides, or allow eval.train_missing=true"
        )
    log.info(
        "%s: not trained for this benchmark and config yet; training it now (cached in %s)", what, folder
    )
    out = train()
    if out is None:
        raise UserError(f"{what}: trainer.fast_dev_run=true trains no usable model; eval needs a real one")
    return out
