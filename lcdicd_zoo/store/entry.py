"""A cache entry's ``manifest.json``: what the entry was built from and the sha256 of each of its files.

A folder is a complete entry exactly when its manifest exists (it is written last) and verifies:
every file it lists exists with the recorded size and sha256, and every recorded input (``expected``)
equals what the caller would build it from now. Anything else is a damaged entry, with a one-line
reason naming the file or the field.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from lcdicd_zoo.store.digest import sha256_file

MANIFEST = "manifest.json"
CACHE_FORMAT = 1
#: what a command does with a damaged entry (top-level key ``cache_on_mismatch``)
ON_MISMATCH = ("rebuild", "refuse")

Hasher = Callable[[Path, str], str]


def canonical(value: Any) -> Any:
    """``value`` as JSON reads it back (tuples become lists, keys strings), for comparisons."""
    return json.loads(json.dumps(value, sort_keys=True, default=str))


def full_hash(root: Path, rel: str) -> str:
    return sha256_file(root / rel)


def file_records(folder: Path, hasher: Hasher = full_hash) -> dict[str, dict[str, Any]]:
    """``{relative path: {"size", "sha256"}}`` of every file under ``folder`` but the manifest."""
    records = {}
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        rel = path.relative_to(folder).as_posix()
        if rel == MANIFEST:
            continue
        records[rel] = {"size": path.stat().st_size, "sha256": hasher(folder, rel)}
    return records


def write_manifest(folder: Path, fields: Mapping[str, Any], hasher: Hasher = full_hash) -> Path:
    """Record ``fields`` and the hashes of every file now in ``folder``; the manifest is written last."""
    files = file_records(folder, hasher)
    manifest = {"cache_format": CACHE_FORMAT, **canonical(dict(fields)), "files": files}
    path = folder / MANIFEST
    tmp = path.with_name(f"{MANIFEST}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    tmp.replace(path)
    return path


class DamagedManifest(ValueError):
    """A ``manifest.json`` that cannot be read as one."""


def read_manifest(folder: Path) -> dict[str, Any] | None:
    """The manifest of ``folder``; None when there is none; :class:`DamagedManifest` when unreadable."""
    path = Path(folder) / MANIFEST
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DamagedManifest(f"{MANIFEST} is not valid JSON ({type(exc).__name__})") from exc
    if not isinstance(data, dict):
        raise DamagedManifest(f"{MANIFEST} is not a JSON object")
    return data


@dataclass(frozen=True)
class Verdict:
    """``ok``: complete and built from what the caller expects; ``missing``: nothing there; ``damaged``."""

    state: Literal["ok", "missing", "damaged"]
    reason: str = ""
    manifest: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.state == "ok"


def check_files(folder: Path, files: Any, hasher: Hasher = full_hash) -> str:
    """Why ``files`` (a manifest's records) do not match ``folder``, naming the file; "" when they do."""
    if not isinstance(files, dict) or not files:
        return f"{MANIFEST} lists no files"
    for rel, rec in sorted(files.items()):
        if not isinstance(rec, dict) or not isinstance(rec.get("sha256"), str):
            return f"{MANIFEST}: files[{rel!r}] has no sha256"
        path = folder / rel
        if not path.is_file():
            return f"{rel}: file missing"
        if path.stat().st_size != rec.get("size"):
            return f"{rel}: {path.stat().st_size} bytes, the manifest records {rec.get('size')}"
        if hasher(folder, rel) != rec["sha256"]:
            return f"{rel}: content differs from the manifest (sha256)"
    return ""


def verify_entry(
    folder: Path, expected: Mapping[str, Any] | None = None, hasher: Hasher = full_hash
) -> Verdict:
    """Check ``folder`` against its manifest: its files' hashes and the recorded ``expected`` fields."""
    folder = Path(folder)
    if not folder.exists():
        return Verdict("missing")
    try:
        manifest = read_manifest(folder)
    except DamagedManifest as exc:
        return Verdict("damaged", str(exc))
    if manifest is None:
        return Verdict("damaged", f"no {MANIFEST} (an unfinished or foreign folder)")
    if manifest.get("cache_format") != CACHE_FORMAT:
        return Verdict("damaged", f"{MANIFEST}: cache_format {manifest.get('cache_format')!r}, expected 1")
    for key, want in canonical(dict(expected or {})).items():
        if manifest.get(key) != want:
            return Verdict("damaged", f"{MANIFEST}: '{key}' differs from this run's (other inputs)")
    reason = check_files(folder, manifest.get("files"), hasher)
    return Verdict("damaged", reason) if reason else Verdict("ok", manifest=manifest)
