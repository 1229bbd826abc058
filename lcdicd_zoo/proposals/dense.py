"""``proposal=dense``: multi-scale sliding windows plus grid5 (size-only: every image of one size has
the same boxes).

A window of scale ``s`` is ``s * W`` wide and ``s * H`` high (the image's aspect); its top-left corner
runs over ``x0 = i * t * W``, ``y0 = k * t * H`` for ``i, k = 0, 1, ...`` while the window fits
(``i * t + s <= 1``), ``t`` the scale's stride. Boxes: grid5's six first (box 0 the full image), then
each scale's windows in row-major order (``y0`` outer, ``x0`` inner).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Annotated, Any

from torch import Tensor

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.markers import Len, Max, Min
from lcdicd_zoo.proposals.base import SizeProposals, as_boxes, grid5_rows

_EPS = 1e-9  # (1 - s) / t computed in floats: 2.9999999 must count as 3


def window_offsets(size: float, stride: float) -> list[float]:
    """Fractions ``i * stride`` with ``i * stride + size <= 1`` (one axis)."""
    return [i * stride for i in range(math.floor((1.0 - size) / stride + _EPS) + 1)]


@dataclass(frozen=True)
class DenseProposals(SizeProposals):
    """grid5 plus sliding windows: ``sizes[i]`` (fraction of each side) moved by ``strides[i]``."""

    sizes: Annotated[tuple[Annotated[float, Min(0, open=True), Max(1)], ...], Len(1)] = (0.25, 0.5)
    strides: Annotated[tuple[Annotated[float, Min(0, open=True), Max(1)], ...], Len(1)] = (0.125, 0.25)

    @staticmethod
    def check_settings(settings: Mapping[str, Any], key: str) -> None:
        """Preflight: one stride per size."""
        if len(settings["sizes"]) != len(settings["strides"]):
            raise ConfigError(
                f"{key}.strides: need one stride per size, got {len(settings['strides'])} strides for "
                f"{len(settings['sizes'])} sizes"
            )

    def __post_init__(self) -> None:
        sizes, strides = tuple(float(s) for s in self.sizes), tuple(float(t) for t in self.strides)
        if len(sizes) != len(strides) or not sizes:
            raise ValueError(f"dense: need one stride per size, got sizes {sizes}, strides {strides}")
        if not all(0 < s <= 1 for s in sizes) or not all(t > 0 for t in strides):
            raise ValueError(f"dense: sizes must be in (0, 1] and strides > 0, got {sizes}, {strides}")
        object.__setattr__(self, "sizes", sizes)  # a Hydra ListConfig becomes a plain tuple
        object.__setattr__(self, "strides", strides)

    def __call__(self, width: int, height: int) -> Tensor:
        w, h = float(width), float(height)
        rows = grid5_rows(w, h)
        for s, t in zip(self.sizes, self.strides, strict=True):
            offsets = window_offsets(s, t)
            rows += [[x * w, y * h, (x + s) * w, (y + s) * h] for y in offsets for x in offsets]
        return as_boxes(rows)
