"""A benchmark's content: the sha256 of its ``annotations.json`` and of every image file it names.

:func:`content_digest` hashes them into one value that keys every cache entry built from the
benchmark (models, map features), so replacing an image retrains and re-encodes what depends on it.
Images are hashed through a :class:`~lcdicd_zoo.store.StatIndex` in ``<cache>/digests/`` (one JSON
file per benchmark folder): a file whose size, mtime and ctime are unchanged is not read again.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from lcdicd_zoo.data.format_v1 import ANNOTATIONS_FILE, Benchmark, FormatError
from lcdicd_zoo.store import StatIndex
from lcdicd_zoo.store.keys import cache_root


def index_for(root: Path, cache_root: Path | None) -> StatIndex:
    """The stat index of benchmark folder ``root`` under ``cache_root`` (None: in memory only)."""
    if cache_root is None:
        return StatIndex(None)
    name = hashlib.sha256(str(Path(root).resolve()).encode()).hexdigest()[:16]
    return StatIndex(Path(cache_root) / "digests" / f"{name}.json")


def content_files(bench: Benchmark, index: StatIndex) -> dict[str, str]:
    """``{file name: sha256}`` of ``annotations.json`` and every image file of ``bench``."""
    names = [ANNOTATIONS_FILE, *sorted({im.file_name for im in bench.images})]
    files = {}
    for name in names:
        try:
            files[name] = index.digest(bench.root, name)
        except OSError as exc:
            raise FormatError(f"{bench.root / name}: cannot be read ({exc.strerror or exc})") from exc
    return files


def content_digest(bench: Benchmark, cache_root: Path | None = None) -> str:
    """The content hash of ``bench`` (16 hex digits), computed once per loaded benchmark."""
    if bench.digest is None:
        index = index_for(bench.root, cache_root)
        files = content_files(bench, index)
        try:
            index.save()
        except OSError:
            pass  # a read-only cache: the index only saves time
        canonical = json.dumps(sorted(files.items()), separators=(",", ":"))
        bench.digest = hashlib.sha256(canonical.encode()).hexdigest()[:16]
    return bench.digest


def benchmark_fingerprint(bench: Benchmark, cache_dir: str | Path | None = None) -> str:
    """The benchmark's part of every cache key built from it: :func:`content_digest`, with its stat
    index under the cache root (``store.keys.cache_root``)."""
    return content_digest(bench, cache_root(cache_dir))
