"""Unsupervised grid proposals (``grid5``, the paper's; ``full``, the no-parts ablation) and batch cropping.

Size-only proposals (:class:`~lcdicd_zoo.proposals.base.SizeProposals`): ``(width, height) -> (n, 4)``
float XYXY boxes in pixel coordinates (pixel (u, v) spans [u, u+1) x [v, v+1), the convention of
:mod:`lcdicd_zoo.data.boxes`), box 0 the full image, ``n == num_boxes`` fixed.
The crops themselves are cut by :func:`lcdicd_zoo.data.tensors.crop_boxes` (re-exported here).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from torch import Tensor

from lcdicd_zoo.data.tensors import crop_boxes
from lcdicd_zoo.proposals.base import SizeProposals, as_boxes, grid5_rows

__all__ = ["FullImageProposals", "Grid5Proposals", "crop_boxes"]


@dataclass(frozen=True)
class Grid5Proposals(SizeProposals):
    """The full image plus five 2/3-size boxes (docs/architecture.md §6.1): centre, top-left,
    top-right, bottom-left, bottom-right, in that order — six OPRs ("a size-six BoLF")."""

    num_boxes: ClassVar[int] = 6

    def __call__(self, width: int, height: int) -> Tensor:
        return as_boxes(grid5_rows(width, height))


@dataclass(frozen=True)
class FullImageProposals(SizeProposals):
    """The full image only: the no-parts ablation (ICD then gives one LoC value per image)."""

    num_boxes: ClassVar[int] = 1

    def __call__(self, width: int, height: int) -> Tensor:
        return as_boxes([[0.0, 0.0, float(width), float(height)]])
