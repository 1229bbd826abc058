"""Find or build one cache entry safely while other processes do the same.

- A **lock per entry** (``.locks/<entry>.lock`` beside it, :mod:`filelock`): one process builds an
  entry, the others wait and then find it built.
- A **temporary folder per process** (``<entry>.tmp-<host>-<pid>-<random>``), published by one atomic
  rename. A published entry is never deleted; a damaged one is first renamed aside
  (``<entry>.damaged-...``), then the new one renamed in, then the damaged copy removed.
- **Stale temporaries** (of killed runs) are removed on the next run: a ``.tmp-`` or ``.damaged-``
  folder is stale exactly when its entry's lock is free, since only the lock holder writes them.
  ``<entry>.partial`` (Lightning checkpoints a rerun resumes from) is kept until the entry is built.
"""

from __future__ import annotations

import logging
import os
import secrets
import shutil
import socket
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from filelock import FileLock, Timeout

from lcdicd_zoo.errors import CacheError
from lcdicd_zoo.store.entry import ON_MISMATCH, Hasher, Verdict, full_hash, verify_entry, write_manifest

log = logging.getLogger(__name__)

TEMP_MARKERS = (".tmp-", ".damaged-")


LOCKS = ".locks"


def key_lock(entry: Path) -> FileLock:
    """The lock of ``entry``: ``.locks/<name>.lock`` in its parent (created on first use and kept)."""
    folder = entry.parent / LOCKS
    folder.mkdir(parents=True, exist_ok=True)
    return FileLock(str(folder / f"{entry.name}.lock"))


def _suffix() -> str:
    host = socket.gethostname().split(".")[0].replace("-", "_") or "host"
    return f"{host}-{os.getpid()}-{secrets.token_hex(3)}"


def temp_folder(entry: Path) -> Path:
    """A fresh folder beside ``entry`` that only this process writes."""
    tmp = entry.with_name(f"{entry.name}.tmp-{_suffix()}")
    tmp.mkdir(parents=True)
    return tmp


def _entry_name(name: str) -> str | None:
    for marker in TEMP_MARKERS:
        if marker in name:
            return name.split(marker, 1)[0]
    return None


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def clean_stale(parent: Path, only: str | None = None, held: bool = False) -> list[Path]:
    """Remove the temporaries of killed runs in ``parent`` (for entry ``only``, or every entry).

    A temporary is removed only when its entry's lock can be taken at once (or ``held``: the caller
    holds it), so another live process's temporary is never touched.
    """
    if not parent.is_dir():
        return []
    removed = []
    stale: dict[str, list[Path]] = {}
    for child in parent.iterdir():
        name = _entry_name(child.name)
        if name is not None and (only is None or name == only):
            stale.setdefault(name, []).append(child)
    for name, paths in sorted(stale.items()):
        lock = key_lock(parent / name)
        if not held:
            try:
                lock.acquire(timeout=0)
            except Timeout:
                continue  # a live process is writing this entry
        try:
            for path in paths:
                _remove(path)
                removed.append(path)
        finally:
            if not held:
                lock.release()
    for path in removed:
        log.info("cache: removed the stale temporary %s (left by a run that was killed)", path)
    return removed


def publish(tmp: Path, entry: Path) -> None:
    """Rename the finished ``tmp`` to ``entry``; a (damaged) folder already there is renamed aside first."""
    if entry.exists():
        aside = entry.with_name(f"{entry.name}.damaged-{_suffix()}")
        entry.rename(aside)
        tmp.rename(entry)
        _remove(aside)
    else:
        tmp.rename(entry)


def _report(entry: Path, verdict: Verdict, on_mismatch: str, what: str) -> None:
    if on_mismatch == "refuse":
        raise CacheError(
            f"cache entry {entry} is damaged ({verdict.reason}); cache_on_mismatch=refuse, so it is not "
            f"rebuilt: delete the folder or run with cache_on_mismatch=rebuild"
        )
    log.warning("cache entry %s is damaged (%s); rebuilding the %s", entry, verdict.reason, what)


def obtain(
    entry: Path,
    build: Callable[[Path], Mapping[str, Any] | None],
    *,
    expected: Mapping[str, Any] | None = None,
    on_mismatch: str = "rebuild",
    what: str = "entry",
    hasher: Hasher = full_hash,
    may_build: Callable[[str | None], None] | None = None,
    lock: bool = True,
) -> Path | None:
    """``entry`` verified, or built now by ``build(tmp)`` (which returns the manifest's fields, or None
    to publish nothing) and published. ``expected``: fields the manifest must record (the inputs).

    ``may_build(reason)`` is called before building a missing (reason None) or damaged entry; it raises
    to forbid it. ``lock=False`` (a
    DDP rank other than 0) builds without the lock and publishes nothing of its own.
    """
    if on_mismatch not in ON_MISMATCH:
        raise ValueError(f"on_mismatch must be one of {ON_MISMATCH}, got {on_mismatch!r}")
    clean_stale(entry.parent)  # killed runs' temporaries beside it (never a live writer's)
    verdict = verify_entry(entry, expected, hasher)
    if verdict.ok:
        return entry
    if verdict.state == "damaged" and on_mismatch == "refuse":
        _report(entry, verdict, on_mismatch, what)
    if may_build is not None:
        may_build(verdict.reason or None)  # building a damaged entry again is building it
    if verdict.state == "damaged":
        _report(entry, verdict, on_mismatch, what)
    if not lock:
        return _build(entry, build, expected, hasher, publish_it=False)
    held = key_lock(entry)
    try:
        held.acquire(timeout=0)
    except Timeout:
        log.info("cache: another process is building %s; waiting for it (lock %s)", entry, held.lock_file)
        held.acquire()
    try:
        clean_stale(entry.parent, only=entry.name, held=True)
        again = verify_entry(entry, expected, hasher)
        if again.ok:
            return entry  # another process built it while this one waited
        if again.state == "damaged" and verdict.state != "damaged":
            _report(entry, again, on_mismatch, what)
        return _build(entry, build, expected, hasher, publish_it=True)
    finally:
        held.release()


def _build(
    entry: Path,
    build: Callable[[Path], Mapping[str, Any] | None],
    expected: Mapping[str, Any] | None,
    hasher: Hasher,
    publish_it: bool,
) -> Path | None:
    tmp = temp_folder(entry)
    try:
        fields = build(tmp)
        if fields is None or not publish_it:
            return None
        write_manifest(tmp, {**dict(fields), **dict(expected or {})}, hasher)
        publish(tmp, entry)
        return entry
    finally:
        if tmp.exists():
            _remove(tmp)
