"""Unsupervised grid proposals (``grid5``, the paper's; ``full``, the no-parts ablation) and batch cropping.

A proposal method is a callable ``(width, height) -> (n, 4)`` float XYXY tensor in pixel coordinates
(pixel (u, v) spans [u, u+1) x [v, v+1), the convention of :mod:`lcdicd_zoo.data.boxes`), with box 0
always the full image and ``n == num_boxes`` fixed, so every image of one size has the same boxes.
The crops themselves are cut by :func:`lcdicd_zoo.data.tensors.crop_boxes` (re-exported here).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import torch
from torch import Tensor

from lcdicd_zoo.data.tensors import crop_boxes

__all__ = ["FullImageProposals", "Grid5Proposals", "crop_boxes"]


def _boxes(rows: list[list[float]]) -> Tensor:
    # fractions are computed in float64 and rounded once into the default dtype
    return torch.tensor(rows, dtype=torch.float64).to(torch.get_default_dtype())


@dataclass(frozen=True)
class Grid5Proposals:
    """The full image plus five 2/3-size boxes (docs/architecture.md §6.1): centre, top-left,
    top-right, bottom-left, bottom-right, in that order — six OPRs ("a size-six BoLF")."""

    num_boxes: ClassVar[int] = 6

    def __call__(self, width: int, height: int) -> Tensor:
        w, h = float(width), float(height)
        return _boxes(
            [
                [0.0, 0.0, w, h],
                [w / 3, h / 3, 2 * w / 3, 2 * h / 3],
                [0.0, 0.0, 2 * w / 3, 2 * h / 3],
                [w / 3, 0.0, w, 2 * h / 3],
                [0.0, h / 3, 2 * w / 3, h],
                [w / 3, h / 3, w, h],
            ]
        )


@dataclass(frozen=True)
class FullImageProposals:
    """The full image only: the no-parts ablation (ICD then gives one LoC value per image)."""

    num_boxes: ClassVar[int] = 1

    def __call__(self, width: int, height: int) -> Tensor:
        return _boxes([[0.0, 0.0, float(width), float(height)]])
