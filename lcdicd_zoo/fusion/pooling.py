"""Pixel-wise pooling of the Y hypotheses' LoC maps: (Y, H, W) -> (H, W) (docs/architecture.md §6.6)."""

from __future__ import annotations

from dataclasses import dataclass

from torch import Tensor


def _check(loc: Tensor) -> Tensor:
    if loc.ndim != 3 or loc.shape[0] == 0:
        raise ValueError(f"need (Y, H, W) LoC maps with Y >= 1, got shape {tuple(loc.shape)}")
    return loc


@dataclass(frozen=True)
class MinPooling:
    """The paper's minimum: a wrong hypothesis raises LoC everywhere, so each pixel keeps its lowest."""

    def __call__(self, loc: Tensor) -> Tensor:
        return _check(loc).amin(dim=0)


@dataclass(frozen=True)
class MeanPooling:
    """The mean over hypotheses (an ablation: wrong hypotheses are not filtered out)."""

    def __call__(self, loc: Tensor) -> Tensor:
        return _check(loc).mean(dim=0)
