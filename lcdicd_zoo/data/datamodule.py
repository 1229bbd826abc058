"""Torch datasets and a LightningDataModule over a format-v1 benchmark.

Sample types (all tensors ``float32`` in [0, 1], channels first):

- :class:`ImageSample` — ``image`` (3, H, W), ``image_id``, ``session``, ``place`` (-1 where unknown).
- :class:`QuerySample` — an :class:`ImageSample` of the query plus ``reference_id`` (its GT map image),
  ``boxes`` (a torchvision ``tv_tensors.BoundingBoxes`` in XYXY query pixels, shape (n, 4)),
  ``category_ids`` (n,), ``changes`` (n strings), ``annotation_ids`` (n,).

Images keep their native size unless ``image_size`` is given (then they are resized to
``(height, width)`` and query boxes are scaled with them). Batches of native-size images of different
sizes are collated as lists (:func:`collate_samples`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, TypedDict

import lightning as L
import torch
from torch.utils.data import DataLoader, Dataset, Subset
from torchvision import tv_tensors

from lcdicd_zoo.data.format_v1 import Benchmark, ImageRecord
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.errors import DataError


class ImageSample(TypedDict):
    image: torch.Tensor
    image_id: int
    session: str
    place: int


class QuerySample(ImageSample):
    reference_id: int
    boxes: tv_tensors.BoundingBoxes
    category_ids: torch.Tensor
    changes: list[str]
    annotation_ids: torch.Tensor


class ImageDataset(Dataset):
    """The images of ``records`` (any role) from ``bench``."""

    def __init__(
        self, bench: Benchmark, records: Sequence[ImageRecord], image_size: Sequence[int] | None = None
    ):
        self.bench, self.records = bench, list(records)
        self.image_size = tuple(image_size) if image_size is not None else None

    def __len__(self) -> int:
        return len(self.records)

    def __getitem__(self, index: int) -> ImageSample:
        rec = self.records[index]
        return ImageSample(
            image=to_tensor(self.bench.load_image(rec), self.image_size),
            image_id=rec.id,
            session=rec.session,
            place=-1 if rec.place is None else rec.place,
        )


class QueryDataset(ImageDataset):
    """The query images of ``bench`` with their GT reference id and changed-object boxes."""

    def __init__(self, bench: Benchmark, image_size: Sequence[int] | None = None):
        super().__init__(bench, sorted(bench.by_role("query"), key=lambda r: r.id), image_size)

    def __getitem__(self, index: int) -> QuerySample:
        base = super().__getitem__(index)
        rec = self.records[index]
        anns = self.bench.annotations_of(rec.id)
        xyxy = torch.tensor([a.xyxy for a in anns], dtype=torch.float32).reshape(-1, 4)
        h, w = rec.height, rec.width
        if self.image_size is not None:
            h, w = self.image_size
            xyxy = xyxy * torch.tensor([w / rec.width, h / rec.height, w / rec.width, h / rec.height])
        return QuerySample(
            **base,
            reference_id=self.bench.reference_of(rec.id),
            boxes=tv_tensors.BoundingBoxes(xyxy, format="XYXY", canvas_size=(h, w)),
            category_ids=torch.tensor([a.category_id for a in anns], dtype=torch.long),
            changes=[a.change for a in anns],
            annotation_ids=torch.tensor([a.id for a in anns], dtype=torch.long),
        )


def collate_samples(samples: list[dict[str, Any]]) -> dict[str, Any]:
    """Stack tensors of equal shape (images of one size); keep everything else as lists."""
    out: dict[str, Any] = {}
    for key in samples[0]:
        values = [s[key] for s in samples]
        if key == "image" and all(v.shape == values[0].shape for v in values):
            out[key] = torch.stack(values)
        elif isinstance(values[0], int):
            out[key] = torch.tensor(values, dtype=torch.long)
        else:
            out[key] = values
    return out


def split_train_val(n: int, val_fraction: float, seed: int) -> tuple[list[int], list[int]]:
    """A seeded split of ``range(n)`` into train and validation indices (at least one each when n >= 2)."""
    if not 0.0 <= val_fraction < 1.0:
        raise ValueError(f"val_fraction must be in [0, 1), got {val_fraction}")
    order = torch.randperm(n, generator=torch.Generator().manual_seed(seed)).tolist()
    n_val = 0 if val_fraction == 0 or n < 2 else min(n - 1, max(1, round(n * val_fraction)))
    return sorted(order[n_val:]), sorted(order[:n_val])


class BenchmarkDataModule(L.LightningDataModule):
    """Serves a benchmark's ``train`` images (with a seeded validation hold-out), ``map`` images and queries.

    ``train_dataloader``/``val_dataloader``: train-role images only (resized to ``image_size``) — the
    independent set the generic AE learns from, never map or query images. ``map_dataloader`` and
    ``query_dataloader`` serve the other roles (native size unless ``image_size`` is given).
    """

    def __init__(
        self,
        bench: Benchmark,
        image_size: Sequence[int] | None = (256, 256),
        batch_size: int = 16,
        val_fraction: float = 0.1,
        num_workers: int = 0,
        seed: int = 0,
    ):
        super().__init__()
        self.bench = bench
        self.image_size = tuple(image_size) if image_size is not None else None
        self.batch_size, self.val_fraction = batch_size, val_fraction
        self.num_workers, self.seed = num_workers, seed
        train = sorted(bench.by_role("train"), key=lambda r: r.id)
        if not train:
            raise DataError(
                f"{bench.root}: the benchmark has no 'train' images to learn from (a converted folder "
                "has them where its dataset has a train split: pairs' train/ or list/train.txt)"
            )
        self._train_all = ImageDataset(bench, train, self.image_size)
        self.train_idx, self.val_idx = split_train_val(len(train), val_fraction, seed)

    def _loader(self, ds: Dataset, shuffle: bool) -> DataLoader:
        gen = torch.Generator().manual_seed(self.seed) if shuffle else None
        return DataLoader(
            ds,
            batch_size=self.batch_size,
            shuffle=shuffle,
            num_workers=self.num_workers,
            collate_fn=collate_samples,
            generator=gen,
            persistent_workers=self.num_workers > 0,
        )

    def train_dataloader(self) -> DataLoader:
        return self._loader(Subset(self._train_all, self.train_idx), shuffle=True)

    def val_dataloader(self) -> DataLoader:
        return self._loader(Subset(self._train_all, self.val_idx), shuffle=False)

    def map_dataloader(self) -> DataLoader:
        return self._loader(
            ImageDataset(self.bench, sorted(self.bench.by_role("map"), key=lambda r: r.id), self.image_size),
            False,
        )

    def query_dataloader(self) -> DataLoader:
        return self._loader(QueryDataset(self.bench, self.image_size), shuffle=False)
