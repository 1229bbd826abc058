"""The feature-extractor contract: a batch of crops in, a batch of vectors out.

A :class:`FeatureExtractor` is an ``nn.Module`` with

- ``input_size`` (h, w): every crop is resized to this before ``forward`` (by the caller);
- ``dim``: the length of each output vector;
- ``forward(crops)``: ``(B, 3, h, w)`` float RGB in [0, 1] -> ``(B, dim)`` float;
- ``prepare(bench, context)`` (optional): load or train what it needs, once, before any ``forward``;
- ``fingerprint()``: a JSON-able dict of everything its output depends on (config, weights file
  hash), which keys the on-disk cache of the map's features;
- ``feature_map(images)`` (optional, for the dense baselines ``feature_diff`` and ``patch_knn``):
  ``(B, 3, H, W)`` float RGB in [0, 1] -> ``(B, C, h, w)``, a spatial feature map of whole images.

A new extractor is a subclass plus a ``conf/feature/<name>.yaml`` whose ``_target_`` points at it;
its name is the file's name (README, "Add a feature extractor"; docs/architecture.md).
"""

from __future__ import annotations

from typing import Any

import torch
from torch import nn

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.errors import ConfigError


class FeatureExtractor(nn.Module):
    input_size: tuple[int, int]
    dim: int

    def prepare(self, bench: Benchmark, context: RunContext) -> None:  # noqa: B027 - optional hook
        """Load or train what ``forward`` needs (called once per benchmark)."""

    def fingerprint(self) -> dict[str, Any]:
        raise NotImplementedError

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError


def has_feature_map(extractor: object) -> bool:
    """Whether ``extractor`` offers a spatial ``feature_map`` (see the module docstring)."""
    return callable(getattr(extractor, "feature_map", None))


def require_feature_map(extractor: object, owner: str) -> None:
    """Refuse, naming ``owner``, an extractor without a spatial ``feature_map``."""
    if not has_feature_map(extractor):
        raise ConfigError(
            f"{owner}: the feature extractor {type(extractor).__name__} has no spatial feature map "
            "(feature_map); give it a backbone that has one, e.g. feature@method.<name>.backbone=generic_ae "
            "or feature@method.<name>.backbone=torchvision"
        )
