"""The siamese networks' training data: the benchmark's train pairs with their change masks.

:class:`ChangePairs`: one item per train pair (format 1.3): its reference and query images and its
change mask (:meth:`~lcdicd_zoo.data.format_v1.Benchmark.train_pair_mask`: segmentation where given,
else boxes, in the query's pixels), all resized to the network's ``input_size`` (images bilinear, as
predicted, the mask by area: a pixel is changed when at least half of what it covers is). Each item
is augmented as a real pair needs (:class:`PairAugment`), drawn from the global torch generator (seeded
by the fit, saved in its checkpoints, so a resumed fit draws the same).

:func:`pair_weights`: sampling weights that give the pairs without change a fixed share of each epoch
(balanced sampling), whatever their share of the data.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
import torch
import torch.nn.functional as F
from torch.utils.data import Dataset

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.markers import Unit, Weight
from lcdicd_zoo.models.siamese.torch_model import resize


@dataclass(frozen=True)
class PairAugment:
    """Per image, uniform in ``[-x, x]``: brightness, contrast and saturation gains ``1 + u`` (each
    image its own: two sessions differ in light); a joint horizontal flip of both images and the mask
    with probability ``flip``; and a random homography on the reference only (each corner moved by up to
    ``warp`` of the image's side; border pixels replicated), which a retrieved, unregistered reference
    needs: the mask stays in the query's pixels."""

    brightness: Unit = 0.2
    contrast: Unit = 0.2
    saturation: Unit = 0.2
    flip: Unit = 0.5
    warp: Weight = 0.04


def _gain(half: float) -> float:
    return float(1 + (torch.rand(()) * 2 - 1) * half)


def photometric(image: torch.Tensor, aug: PairAugment) -> torch.Tensor:
    """(3, H, W) in [0, 1]: brightness gain, contrast about the mean, saturation about the grey."""
    x = image * _gain(aug.brightness)
    mean = x.mean()
    x = (x - mean) * _gain(aug.contrast) + mean
    grey = x.mean(dim=0, keepdim=True)
    x = (x - grey) * _gain(aug.saturation) + grey
    return x.clamp(0, 1)


def random_homography(height: int, width: int, warp: float) -> np.ndarray:
    """A 3x3 homography (output pixel -> source pixel) moving each corner by up to ``warp`` of the side."""
    corners = np.array([[0, 0], [width - 1, 0], [width - 1, height - 1], [0, height - 1]], dtype=np.float32)
    shift = (torch.rand(4, 2).numpy() * 2 - 1) * warp * np.array([width, height], dtype=np.float32)
    return cv2.getPerspectiveTransform(corners, (corners + shift).astype(np.float32))


def warp_image(image: torch.Tensor, homography: np.ndarray) -> torch.Tensor:
    """(3, H, W): sample ``image`` at ``homography(x, y)`` for every output pixel (bilinear, replicated
    border) — one ``grid_sample`` over the whole grid."""
    _, h, w = image.shape
    ys, xs = torch.meshgrid(
        torch.arange(h, dtype=torch.float32), torch.arange(w, dtype=torch.float32), indexing="ij"
    )
    pts = (
        torch.stack([xs, ys, torch.ones_like(xs)], dim=-1)
        @ torch.as_tensor(homography, dtype=torch.float32).T
    )
    src = pts[..., :2] / pts[..., 2:].clamp(min=1e-8)
    grid = torch.stack([src[..., 0] / (w - 1) * 2 - 1, src[..., 1] / (h - 1) * 2 - 1], dim=-1)
    return F.grid_sample(image[None], grid[None], mode="bilinear", padding_mode="border", align_corners=True)[
        0
    ]


def augment_pair(
    reference: torch.Tensor, query: torch.Tensor, mask: torch.Tensor, aug: PairAugment
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    reference, query = photometric(reference, aug), photometric(query, aug)
    if aug.warp > 0:
        reference = warp_image(
            reference, random_homography(reference.shape[-2], reference.shape[-1], aug.warp)
        )
    if float(torch.rand(())) < aug.flip:
        reference, query, mask = reference.flip(-1), query.flip(-1), mask.flip(-1)
    return reference, query, mask


def resize_image(image: torch.Tensor, size: Sequence[int]) -> torch.Tensor:
    """(3, H, W) -> (3, h, w) by :func:`~.torch_model.resize` (the prediction's and the graph's resize)."""
    return resize(image[None], size)[0]


def resize_mask(mask: np.ndarray, size: Sequence[int]) -> torch.Tensor:
    """Bool (H, W) -> float (1, h, w) of 0 / 1: changed where at least half of the covered area is."""
    area = F.interpolate(torch.from_numpy(mask).float()[None, None], size=tuple(size), mode="area")[0]
    return (area >= 0.5).float()


class ChangePairs(Dataset):
    """Item ``i``: ``{"reference", "query": (3, h, w) in [0, 1], "mask": (1, h, w) 0 / 1}``."""

    def __init__(
        self, bench: Benchmark, input_size: Sequence[int], augment: PairAugment | None = None
    ) -> None:
        self.pairs = list(bench.train_pairs)
        self.size = (int(input_size[0]), int(input_size[1]))
        self.augment = augment
        ids = sorted({i for p in self.pairs for i in (p.query_id, p.reference_id)})
        self.images = {i: resize_image(to_tensor(bench.load_image(i)), self.size) for i in ids}
        self.masks = [resize_mask(bench.train_pair_mask(p), self.size) for p in self.pairs]

    def __len__(self) -> int:
        return len(self.pairs)

    def has_change(self) -> torch.Tensor:
        """(n,) bool: which pairs have a changed pixel at the network's size."""
        return torch.tensor([bool(m.any()) for m in self.masks], dtype=torch.bool)

    def __getitem__(self, i: int) -> dict[str, Any]:
        pair = self.pairs[i]
        reference, query, mask = self.images[pair.reference_id], self.images[pair.query_id], self.masks[i]
        if self.augment is not None:
            reference, query, mask = augment_pair(reference, query, mask, self.augment)
        return {"reference": reference, "query": query, "mask": mask}


def pair_weights(has_change: torch.Tensor, no_change_share: float) -> torch.Tensor:
    """Sampling weights (summing to 1) under which the pairs without change are drawn with probability
    ``no_change_share`` in all, evenly among them; the changed pairs share the rest evenly. With no pair
    of one kind, every pair weighs the same.

    By hand: 1 unchanged and 3 changed pairs, share 0.25: the unchanged pair weighs 0.25, each changed
    one 0.75 / 3 = 0.25 (the data's own share); share 0.5: 0.5 and 1/6 each.
    """
    n = len(has_change)
    n_changed = int(has_change.sum())
    if n_changed in (0, n):
        return torch.full((n,), 1.0 / n, dtype=torch.float64)
    changed = (1 - no_change_share) / n_changed
    unchanged = no_change_share / (n - n_changed)
    return torch.where(has_change, changed, unchanged).to(torch.float64)
