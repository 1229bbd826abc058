"""The place feature's training data: the train role's proposal crops, labelled by (place, box).

Which train images show one place (:func:`place_groups`): their ``place`` where the train images have
places that repeat (the synthetic benchmarks: every train place in four sessions), else the train
pairs (1.3): the two images of a train pair show one place (a converted dataset, whose train images
have no place), pairs that share an image joined into one group. Below, "place" is such a group.

Labels (:func:`part_labels`): crop ``(place, box j)`` of a train image gets the class
``rank(place) * n_boxes + j``, ``rank`` the place's position among the sorted distinct places; the
session does not enter the label. So two crops are a positive pair exactly when they show the same
place through the same box in two images (the train role has one image per place and session, i.e.
another session); every other pair, another place or another box of the same place, is a negative.
Each place's boxes are those of its first image (the lowest id): a size-only proposal method
(``grid5``) gives every image the same boxes anyway, and an image-reading one (``regions``) would
otherwise give box ``j`` of two sessions unrelated contents.

:class:`PlaceCrops`: one item per class; it holds every image of that class's place cropped at the
class's box, each box jittered (shift, zoom: the benchmark's camera jitter) and each crop
colour-jittered (brightness, contrast, saturation), drawn from the global torch generator (seeded by
the fit; saved in its checkpoints, so a resumed fit draws the same).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import torch

from lcdicd_zoo.data.format_v1 import Benchmark, ImageRecord
from lcdicd_zoo.data.tensors import crop_boxes, to_tensor
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.markers import Unit, Weight
from lcdicd_zoo.proposals import proposal_boxes


def part_labels(places: Sequence[int], n_boxes: int) -> torch.Tensor:
    """(n_images,) places -> (n_images, n_boxes) class of each (image, box): ``rank(place) * n_boxes + j``.

    By hand: places (7, 3, 7, 3) (two sessions of each of places 3 and 7), two boxes each. Ranks:
    3 -> 0, 7 -> 1, so image 0 (place 7) gets classes (2, 3), image 1 (3) (0, 1), image 2 (7)
    (2, 3), image 3 (3) (0, 1). Positives: (image 0, box 0) and (image 2, box 0), class 2 (same
    place, same box, the other session); (image 0, box 0) against (image 0, box 1) is a negative
    (class 2 vs 3: another box), against (image 1, box 0) too (class 2 vs 0: another place).
    """
    rank = {p: i for i, p in enumerate(sorted(set(int(p) for p in places)))}
    base = torch.tensor([rank[int(p)] * n_boxes for p in places], dtype=torch.long)
    return base[:, None] + torch.arange(n_boxes)


@dataclass(frozen=True)
class Augment:
    """Per crop, uniform in ``[-x, x]``: the box centre moved by ``shift`` of its size, its sides scaled
    by ``e^u``, ``|u| <= ln(1 + scale)``; brightness, contrast and saturation gains ``1 + u``."""

    shift: Weight = 0.06
    scale: Weight = 0.08
    brightness: Unit = 0.2
    contrast: Unit = 0.2
    saturation: Unit = 0.2


def _uniform(n: int, half: float) -> torch.Tensor:
    return (torch.rand(n) * 2 - 1) * half


def jitter_boxes(boxes: torch.Tensor, aug: Augment) -> torch.Tensor:
    """(n, 4) XYXY -> (n, 4): centres shifted, sides zoomed (one factor for both), not clipped
    (``roi_align`` takes the edge pixel beyond the image)."""
    n = len(boxes)
    w, h = boxes[:, 2] - boxes[:, 0], boxes[:, 3] - boxes[:, 1]
    cx = (boxes[:, 0] + boxes[:, 2]) / 2 + _uniform(n, aug.shift) * w
    cy = (boxes[:, 1] + boxes[:, 3]) / 2 + _uniform(n, aug.shift) * h
    f = torch.exp(_uniform(n, math.log1p(aug.scale)))
    return torch.stack([cx - f * w / 2, cy - f * h / 2, cx + f * w / 2, cy + f * h / 2], dim=1)


def jitter_colour(crops: torch.Tensor, aug: Augment) -> torch.Tensor:
    """(n, 3, h, w) in [0, 1]: brightness, contrast (about each crop's mean), saturation (about its
    grey), each a per-crop gain; clamped to [0, 1]."""
    n = len(crops)
    x = crops * (1 + _uniform(n, aug.brightness)).view(n, 1, 1, 1)
    mean = x.mean(dim=(1, 2, 3), keepdim=True)
    x = (x - mean) * (1 + _uniform(n, aug.contrast)).view(n, 1, 1, 1) + mean
    grey = (0.299 * x[:, 0] + 0.587 * x[:, 1] + 0.114 * x[:, 2]).unsqueeze(1)
    x = (x - grey) * (1 + _uniform(n, aug.saturation)).view(n, 1, 1, 1) + grey
    return x.clamp(0, 1)


def _repeats(groups: Sequence[Sequence[object]]) -> bool:
    """At least two places, one of them seen in two images or more: positives and negatives exist."""
    return len(groups) >= 2 and max(len(g) for g in groups) >= 2


def pair_groups(bench: Benchmark) -> list[list[int]]:
    """The train images of the train pairs grouped by the pairs that join them (connected
    components), each group's ids sorted, groups ordered by their lowest id.

    By hand: pairs (2, 1), (4, 3), (3, 5) -> groups [1, 2] and [3, 4, 5] (4-3 and 3-5 share image 3).
    """
    parent: dict[int, int] = {}

    def root(i: int) -> int:
        while parent.setdefault(i, i) != i:
            parent[i] = parent[parent[i]]  # path halving
            i = parent[i]
        return i

    for tp in bench.train_pairs:
        a, b = root(tp.query_id), root(tp.reference_id)
        parent[max(a, b)] = min(a, b)
    groups: dict[int, list[int]] = {}
    for i in sorted(parent):
        groups.setdefault(root(i), []).append(i)
    return [groups[k] for k in sorted(groups)]


def place_groups(bench: Benchmark) -> tuple[list[ImageRecord], dict[int, int], str]:
    """The train images place_net learns from (sorted by id), the place of each (image id -> an int)
    and its source: ``places`` (the train images' own, where they repeat) or ``train_pairs`` (the
    group number of :func:`pair_groups`). Refused (before any work): neither gives two places, one of
    them in two images."""
    records = sorted((r for r in bench.by_role("train") if r.place is not None), key=lambda r: r.id)
    by_place: dict[int, list[ImageRecord]] = {}
    for r in records:
        by_place.setdefault(int(r.place), []).append(r)  # type: ignore[arg-type]
    if by_place and _repeats(list(by_place.values())):
        return records, {r.id: int(r.place) for r in records}, "places"  # type: ignore[arg-type]
    groups = pair_groups(bench)
    if groups and _repeats(groups):
        place = {i: g for g, ids in enumerate(groups) for i in ids}
        return [bench.image(i) for i in sorted(place)], place, "train_pairs"
    raise UserError(
        f"{bench.root}: place_net needs train images of at least two places, one of them in two "
        f"sessions or more (train images with a place), or train pairs (1.3: the two images of a pair "
        f"show one place) of two pairs or more; found {len(by_place)} train places, "
        f"{len(bench.train_pairs)} train pairs (or give a trained one: place_net.checkpoint=)"
    )


class PlaceCrops(torch.utils.data.Dataset):
    """Item ``c``: ``{"crops": (k, 3, h, w), "labels": (k,) = c}``, the ``k`` images of class ``c``'s
    place cut at its box (augmented when ``augment`` is given). Images are decoded once; ``source``
    says where the places came from (:func:`place_groups`)."""

    def __init__(
        self, bench: Benchmark, proposal: Any, size: Sequence[int], augment: Augment | None = None
    ) -> None:
        records, place, self.source = place_groups(bench)
        places = sorted(set(place.values()))
        by_place = {p: [r for r in records if place[r.id] == p] for p in places}
        self.size, self.augment = (int(size[0]), int(size[1])), augment
        self.images = [to_tensor(bench.load_image(r.id)) for r in records]  # decoded once, as eval's crops
        index = {r.id: i for i, r in enumerate(records)}
        boxes = {p: proposal_boxes(proposal, self.images[index[v[0].id]]) for p, v in by_place.items()}
        self.n_boxes = min(len(b) for b in boxes.values())  # an image-reading method: the common prefix
        self.labels = part_labels([place[r.id] for r in records], self.n_boxes)
        self.members = [[index[r.id] for r in by_place[p]] for p in places]  # per place rank: its images
        # boxes as fractions of the first image's sides: another session's image may have another size
        self.boxes = []
        for p in places:
            first = self.images[index[by_place[p][0].id]]
            self.boxes.append(boxes[p][: self.n_boxes].float() / _sides(first))

    def __len__(self) -> int:
        return len(self.members) * self.n_boxes

    def __getitem__(self, c: int) -> dict[str, torch.Tensor]:
        place, j = divmod(int(c), self.n_boxes)
        members = self.members[place]
        images = [self.images[i] for i in members]
        box = torch.cat([self.boxes[place][j : j + 1] * _sides(im) for im in images])
        if self.augment is not None:
            box = jitter_boxes(box, self.augment)
        if all(im.shape == images[0].shape for im in images):  # one roi_align call for the class
            crops = crop_boxes(torch.stack(images), box[:, None], self.size)
        else:
            crops = torch.cat(
                [crop_boxes(im[None], b[None], self.size) for im, b in zip(images, box, strict=True)]
            )
        if self.augment is not None:
            crops = jitter_colour(crops, self.augment)
        return {"crops": crops, "labels": self.labels[members, j]}


def _sides(image: torch.Tensor) -> torch.Tensor:
    """(3, H, W) -> (W, H, W, H): divides XYXY pixel boxes into fractions."""
    h, w = image.shape[-2:]
    return torch.tensor([w, h, w, h], dtype=torch.float32)


def collate_classes(items: list[dict[str, torch.Tensor]]) -> dict[str, torch.Tensor]:
    """A batch of classes: every class's crops and labels, concatenated."""
    return {k: torch.cat([it[k] for it in items]) for k in ("crops", "labels")}
