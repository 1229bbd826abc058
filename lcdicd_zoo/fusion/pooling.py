"""Pixel-wise pooling of the Y hypotheses' LoC maps into one (DESIGN §3.6): (Y, H, W) -> (H, W)."""

from __future__ import annotations

from torch import Tensor

from lcdicd_zoo.fusion.registry import POOLINGS


def _check(loc: Tensor) -> Tensor:
    if loc.ndim != 3 or loc.shape[0] == 0:
        raise ValueError(f"need (Y, H, W) LoC maps with Y >= 1, got shape {tuple(loc.shape)}")
    return loc


@POOLINGS.register("min")
class MinPooling:
    """The paper's minimum: a wrong hypothesis raises LoC everywhere, so each pixel keeps its lowest."""

    name = "min"

    def __call__(self, loc: Tensor) -> Tensor:
        return _check(loc).amin(dim=0)

    def __repr__(self) -> str:
        return "MinPooling()"


@POOLINGS.register("mean")
class MeanPooling:
    """The mean over hypotheses (an ablation: wrong hypotheses are not filtered out)."""

    name = "mean"

    def __call__(self, loc: Tensor) -> Tensor:
        return _check(loc).mean(dim=0)

    def __repr__(self) -> str:
        return "MeanPooling()"
