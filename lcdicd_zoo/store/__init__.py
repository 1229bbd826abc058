"""Cache entries that cannot lie or break: content hashes, manifests, per-key locks, atomic publish.

Every cache entry (a generated benchmark, a trained model, a map's features) is one folder whose
``manifest.json`` records the sha256 of each of its files and what the entry was built from; a load
verifies both (docs/architecture.md §9). :func:`obtain` is the one way to find or build an entry.
"""

from lcdicd_zoo.store.digest import StatIndex, sha256_file
from lcdicd_zoo.store.entry import (
    MANIFEST,
    ON_MISMATCH,
    Verdict,
    read_manifest,
    verify_entry,
    write_manifest,
)
from lcdicd_zoo.store.publish import clean_stale, key_lock, obtain

__all__ = [
    "MANIFEST",
    "ON_MISMATCH",
    "StatIndex",
    "Verdict",
    "clean_stale",
    "key_lock",
    "obtain",
    "read_manifest",
    "sha256_file",
    "verify_entry",
    "write_manifest",
]
