"""Content hashes of files (sha256, streamed) and a stat index that skips rehashing unchanged files.

The index maps a file's ``(size, mtime_ns, ctime_ns)`` to its sha256. Any write to a file changes
its ctime, which no file tool can set back (``touch`` and ``cp -p`` set mtime only), so a file whose
three values are unchanged is taken as unchanged; any other file is hashed again in full. A file
changed less than ``RACY_S`` seconds before it was hashed is not remembered (a second write within
the file system's timestamp tick could keep all three values; git calls this "racy"). The index is
an accelerator, never the truth: a missing or unreadable index only costs a full hash.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from pathlib import Path

CHUNK = 1 << 20
RACY_S = 2.0


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: Path) -> str:
    """The sha256 of a file's bytes, read in 1 MiB chunks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(CHUNK):
            h.update(chunk)
    return h.hexdigest()


def stamp(path: Path) -> list[int]:
    """``[size, mtime_ns, ctime_ns]`` of a file (raises OSError when it is missing)."""
    st = os.stat(path)
    return [st.st_size, st.st_mtime_ns, st.st_ctime_ns]


class StatIndex:
    """sha256 per file of one folder, kept in ``path`` (a JSON file) and reused while the file's stamp holds.

    ``path=None`` keeps the index in memory only (every file is hashed once per process).
    """

    def __init__(self, path: Path | None, racy_s: float = RACY_S) -> None:
        self.path, self.racy_ns = path, int(racy_s * 1e9)
        self._entries: dict[str, list] = {}
        self._changed = False
        if path is not None:
            try:
                loaded = json.loads(Path(path).read_text(encoding="utf-8"))
                if isinstance(loaded, dict):
                    self._entries = {k: v for k, v in loaded.items() if isinstance(v, list) and len(v) == 4}
            except (OSError, ValueError):
                self._entries = {}

    def digest(self, root: Path, rel: str) -> str:
        """The sha256 of ``root / rel``: from the index when its stamp is unchanged, else hashed now."""
        path = Path(root) / rel
        now = stamp(path)
        known = self._entries.get(rel)
        if known is not None and known[:3] == now:
            return str(known[3])
        value = sha256_file(path)
        if time.time_ns() - max(now[1], now[2]) >= self.racy_ns:
            self._entries[rel] = [*now, value]
            self._changed = True
        else:
            self._entries.pop(rel, None)  # changed just now: hashed again next time
        return value

    def save(self) -> None:
        """Write the index if a file was hashed (atomically; a concurrent writer's index is as valid)."""
        if self.path is None or not self._changed:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f"{self.path.name}.tmp-{os.getpid()}")
        tmp.write_text(json.dumps(self._entries, separators=(",", ":")), encoding="utf-8")
        tmp.replace(self.path)
        self._changed = False


def file_digest(path: Path) -> str:
    """The first 16 hex digits of ``path``'s sha256: a weights file's identity in a cache key."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
