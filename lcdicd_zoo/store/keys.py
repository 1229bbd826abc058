"""Cache identity: where the cache is, what a key hashes, and a built component's config fingerprint.

A model entry is ``<cache>/models/<name>/<config_key(payload)>/``, a map-feature entry
``<cache>/features/map-<config_key(payload)>/`` (docs/architecture.md §9). The benchmark's part of a
payload, its content hash, is :func:`lcdicd_zoo.data.content.benchmark_fingerprint`: it reads the
benchmark, which lives in ``data/``, above this layer.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

CACHE_ENV = "LCDICD_ZOO_CACHE"

#: class paths as cache keys hold them, for the components whose module moved after entries were keyed
#: on their path: a key keeps the old path, so no cache entry changes its key (docs/architecture.md §9)
KEYED_AS = {
    "lcdicd_zoo.proposals.detector.DetectorProposals": (
        "lcdicd_zoo.models.proposal_net.proposal.DetectorProposals"
    ),
}


def key_target(path: str) -> str:
    """The class path ``path`` as a cache key holds it (:data:`KEYED_AS`, else itself)."""
    return KEYED_AS.get(path, path)


def key_config(value: Any) -> Any:
    """A plain config with every ``_target_`` as a key holds it (:func:`key_target`), for key payloads."""
    if isinstance(value, Mapping):
        return {
            k: key_target(v) if k == "_target_" and isinstance(v, str) else key_config(v)
            for k, v in value.items()
        }
    if isinstance(value, list):
        return [key_config(v) for v in value]
    return value


def default_cache_dir() -> Path:
    """``$LCDICD_ZOO_CACHE``, else ``$XDG_CACHE_HOME/lcdicd_zoo``, else ``~/.cache/lcdicd_zoo``."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base).expanduser() / "lcdicd_zoo"


def cache_root(cache_dir: str | Path | None = None) -> Path:
    """The cache root: ``cache_dir`` if given, else ``$LCDICD_ZOO_CACHE`` or ``~/.cache/lcdicd_zoo``."""
    return Path(cache_dir).expanduser() if cache_dir else default_cache_dir()


def config_key(payload: Mapping[str, Any]) -> str:
    """The entry's key: the first 16 hex digits of the sha256 of ``payload`` as canonical JSON."""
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


def fingerprint(component: Any) -> dict[str, Any]:
    """``{"_target_": <import path>, **constructor arguments}`` of a dataclass component.

    This is the component's config as ``hydra.utils.instantiate`` read it, so a cache keyed on it
    changes exactly when the config does.
    """
    if not dataclasses.is_dataclass(component) or isinstance(component, type):
        raise TypeError(
            f"{type(component).__name__} is not a dataclass instance: it has no config fingerprint"
        )
    own = getattr(component, "fingerprint", None)
    if callable(own):  # a component holding weights (proposal=detector) keys on what it loaded
        return own()
    return {"_target_": class_key(component), **dataclasses.asdict(component)}


def class_key(component: Any) -> str:
    """``component``'s class path as a cache key holds it (:func:`key_target`)."""
    cls = type(component)
    return key_target(f"{cls.__module__}.{cls.__qualname__}")
