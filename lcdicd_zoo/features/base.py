"""The feature-extractor contract: a batch of crops in, a batch of vectors out.

A :class:`FeatureExtractor` is an ``nn.Module`` with

- ``input_size`` (h, w): every crop is resized to this before ``forward`` (by the caller);
- ``dim``: the length of each output vector;
- ``forward(crops)``: ``(B, 3, h, w)`` float RGB in [0, 1] -> ``(B, dim)`` float;
- ``prepare(bench, context)`` (optional): load or train what it needs, once, before any ``forward``;
- ``fingerprint()``: a JSON-able dict of everything its output depends on (config, weights file
  hash), which keys the on-disk cache of the map's features.

Register a new one with ``@FEATURES.register("name")`` and point a ``conf/feature/<name>.yaml`` at it
with ``_target_`` (README, "Add a feature extractor").
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import torch
from torch import nn

from lcdicd_zoo.registry import Registry

FEATURES: Registry[type] = Registry("feature")


def list_features(pattern: str = "*") -> list[str]:
    import lcdicd_zoo.features.generic_ae  # noqa: F401 - registers the built-in extractors
    import lcdicd_zoo.features.thumbnail  # noqa: F401

    return FEATURES.names(pattern)


def file_digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


class FeatureExtractor(nn.Module):
    input_size: tuple[int, int]
    dim: int

    def prepare(self, bench: Any, context: Any) -> None:  # noqa: B027 - optional hook
        """Load or train what ``forward`` needs (called once per benchmark)."""

    def fingerprint(self) -> dict[str, Any]:
        raise NotImplementedError

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError
