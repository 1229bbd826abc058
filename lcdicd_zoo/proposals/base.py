"""The proposal interface: an image (and, for an oracle, its annotations) -> (n, 4) XYXY boxes, box 0
the full image (docs/architecture.md §6.1).

Every built-in method is a frozen dataclass whose fields are its config. Two kinds:

- size-only (``reads_image = False``: ``grid5``, ``full``, ``dense``): also callable as
  ``proposal(width, height)``; every image of one size has the same boxes, so a batch of one size is
  cropped with one box set and the query's box grid is shared;
- image-reading (``reads_image = True``: ``regions``, ``gt``): :meth:`boxes` looks at the pixels or the
  annotations; the part count varies per image.

:func:`proposal_boxes` is the one call every caller makes; a user's own plain ``(width, height)``
callable still works through it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import torch
from torch import Tensor


def as_boxes(rows: Sequence[Sequence[float]] | Tensor) -> Tensor:
    """(n, 4) boxes in the default dtype; fractions computed in float64 are rounded once."""
    return torch.as_tensor(rows, dtype=torch.float64).reshape(-1, 4).to(torch.get_default_dtype())


def grid5_rows(width: float, height: float) -> list[list[float]]:
    """The full image and the five 2/3-size boxes of §6.1 (centre, top-left, top-right, bottom-left,
    bottom-right), as float64 rows."""
    w, h = float(width), float(height)
    return [
        [0.0, 0.0, w, h],
        [w / 3, h / 3, 2 * w / 3, 2 * h / 3],
        [0.0, 0.0, 2 * w / 3, 2 * h / 3],
        [w / 3, 0.0, w, 2 * h / 3],
        [0.0, h / 3, 2 * w / 3, h],
        [w / 3, h / 3, w, h],
    ]


class SizeProposals:
    """A proposal method whose boxes depend on the image size alone: ``__call__(width, height)``."""

    reads_image: ClassVar[bool] = False
    reads_ground_truth: ClassVar[bool] = False

    def __call__(self, width: int, height: int) -> Tensor:
        raise NotImplementedError

    def boxes(self, image: Tensor, annotations: Sequence[Any] | None = None) -> Tensor:
        """(n, 4) XYXY boxes of a (3, H, W) image (only its size is read)."""
        return self(int(image.shape[-1]), int(image.shape[-2]))


def proposal_boxes(proposal: Any, image: Tensor, annotations: Sequence[Any] | None = None) -> Tensor:
    """(n, 4) XYXY boxes of one (3, H, W) image in [0, 1]; ``annotations`` the image's own
    (``Annotation`` records; read only by an oracle such as ``gt``). A plain ``(width, height)``
    callable (a user's own proposal) is called with the size."""
    if hasattr(proposal, "boxes"):
        return proposal.boxes(image, annotations)
    return proposal(int(image.shape[-1]), int(image.shape[-2]))


def prepare_proposal(proposal: Any, bench: Any, context: Any) -> None:
    """Let a proposal that needs weights (``detector``) load or train them; the others have nothing
    to prepare. ``bench`` the benchmark a trained network comes from (None: none)."""
    prepare = getattr(proposal, "prepare", None)
    if callable(prepare):
        prepare(bench, context)


def reads_image(proposal: Any) -> bool:
    """Whether the boxes depend on more than the image size (then they are computed per image)."""
    return bool(getattr(proposal, "reads_image", False))


def reads_ground_truth(proposal: Any) -> bool:
    """Whether the proposal reads the image's annotations (an oracle)."""
    return bool(getattr(proposal, "reads_ground_truth", False))
