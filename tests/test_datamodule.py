"""Datasets and the LightningDataModule over a format-v1 benchmark."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from torchvision import tv_tensors

from lcdicd_zoo.data.datamodule import BenchmarkDataModule, QueryDataset, split_train_val
from lcdicd_zoo.data.format_v1 import load_benchmark


def test_query_samples_carry_boxes_and_reference(small_benchmark: Path) -> None:
    b = load_benchmark(small_benchmark)
    ds = QueryDataset(b)
    s = ds[0]
    assert s["image_id"] == 20 and s["reference_id"] == 10
    assert s["image"].shape == (3, 30, 40) and s["image"].dtype == torch.float32
    assert 0.0 <= float(s["image"].min()) and float(s["image"].max()) <= 1.0
    assert isinstance(s["boxes"], tv_tensors.BoundingBoxes) and s["boxes"].format.name == "XYXY"
    torch.testing.assert_close(
        s["boxes"].as_subclass(torch.Tensor), torch.tensor([[2, 3, 12, 11], [20, 5.5, 35.5, 15.5]])
    )
    assert s["changes"] == ["appeared", "replaced"] and s["category_ids"].tolist() == [1, 2]


def test_resized_queries_scale_their_boxes(small_benchmark: Path) -> None:
    s = QueryDataset(load_benchmark(small_benchmark), image_size=(60, 20))[0]  # (h, w): x * 0.5, y * 2
    assert s["image"].shape == (3, 60, 20)
    torch.testing.assert_close(s["boxes"].as_subclass(torch.Tensor)[0], torch.tensor([1.0, 6.0, 6.0, 22.0]))
    assert s["boxes"].canvas_size == (60, 20)


def test_split_is_seeded_and_disjoint() -> None:
    tr, va = split_train_val(20, 0.25, seed=3)
    assert len(va) == 5 and sorted(tr + va) == list(range(20))
    assert split_train_val(20, 0.25, seed=3) == (tr, va)
    assert split_train_val(20, 0.25, seed=4) != (tr, va)
    assert split_train_val(1, 0.5, seed=0) == ([0], [])
    with pytest.raises(ValueError):
        split_train_val(10, 1.0, seed=0)


def test_datamodule_serves_roles(small_benchmark: Path) -> None:
    dm = BenchmarkDataModule(
        load_benchmark(small_benchmark), image_size=(16, 16), batch_size=2, val_fraction=0.0
    )
    (batch,) = list(dm.train_dataloader())
    assert batch["image"].shape == (1, 3, 16, 16) and batch["image_id"].tolist() == [1]  # train role only
    maps = list(dm.map_dataloader())
    assert [i for b in maps for i in b["image_id"].tolist()] == [10, 11, 12]
    queries = list(dm.query_dataloader())
    assert [i for b in queries for i in b["image_id"].tolist()] == [20, 21]
    assert len(queries[0]["boxes"]) == 2  # per-sample box lists, not stacked


def test_datamodule_refuses_benchmark_without_train_images(small_benchmark: Path) -> None:
    b = load_benchmark(small_benchmark)
    b.images = [im for im in b.images if im.role != "train"]
    with pytest.raises(ValueError, match="no 'train' images"):
        BenchmarkDataModule(b)
