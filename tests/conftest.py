"""Shared fixtures: a small hand-made format-v1 folder, independent of the synthetic generator."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lcdicd_zoo.data.format_v1 import write_image
from lcdicd_zoo.data.masks import rle_encode


def write_small_benchmark(root: Path, seed: int = 0) -> dict:
    """Write a valid format-v1 folder: 1 train, 3 map, 2 query images (40x30), 3 annotations.

    Returns the JSON written (tests mutate copies of it to build bad inputs).
    """
    rng = np.random.default_rng(seed)
    images = [
        {
            "id": 1,
            "file_name": "img/train_0.png",
            "width": 40,
            "height": 30,
            "session": "WI",
            "place": 9,
            "role": "train",
        },
        {
            "id": 10,
            "file_name": "img/map_0.png",
            "width": 40,
            "height": 30,
            "session": "SU",
            "place": 0,
            "role": "map",
        },
        {
            "id": 11,
            "file_name": "img/map_1.png",
            "width": 40,
            "height": 30,
            "session": "AU",
            "place": 1,
            "role": "map",
        },
        {
            "id": 12,
            "file_name": "img/map_2.png",
            "width": 40,
            "height": 30,
            "session": "SP",
            "place": 2,
            "role": "map",
        },
        {
            "id": 20,
            "file_name": "img/query_0.png",
            "width": 40,
            "height": 30,
            "session": "WI",
            "place": 0,
            "role": "query",
        },
        {
            "id": 21,
            "file_name": "img/query_1.png",
            "width": 40,
            "height": 30,
            "session": "SP",
            "place": 1,
            "role": "query",
        },
    ]
    for im in images:
        write_image(
            root / im["file_name"], rng.integers(0, 256, (im["height"], im["width"], 3), dtype=np.uint8)
        )
    data = {
        "info": {"name": "small", "version": "1"},
        "images": images,
        "categories": [{"id": 1, "name": "car"}, {"id": 2, "name": "poster"}],
        "annotations": [
            {
                "id": 1,
                "image_id": 20,
                "category_id": 1,
                "bbox": [2.0, 3.0, 10.0, 8.0],
                "area": 80.0,
                "iscrowd": 0,
                "change": "appeared",
            },
            {
                "id": 2,
                "image_id": 20,
                "category_id": 2,
                "bbox": [20.0, 5.5, 15.5, 10.0],
                "area": 155.0,
                "iscrowd": 0,
                "change": "replaced",
            },
            {
                "id": 3,
                "image_id": 21,
                "category_id": 1,
                "bbox": [0.0, 0.0, 40.0, 30.0],
                "area": 1200.0,
                "iscrowd": 0,
                "change": "disappeared",
            },
        ],
        "pairs": [{"query_id": 20, "reference_id": 10}, {"query_id": 21, "reference_id": 11}],
    }
    (root / "annotations.json").write_text(json.dumps(data), encoding="utf-8")
    return data


def add_train_pairs(root: Path, data: dict) -> dict:
    """Make the small benchmark at ``root`` a 1.3 one: train images 2 (40x30, like train image 1) and 3
    (20x10), and two train pairs: 1 = query 1 / reference 2 with an ``appeared`` box [2, 3, 10, 8] and
    a ``changed`` object whose RLE mask (rows 10..11, columns 21..23) lies inside its box
    [20, 10, 5, 5]; 2 = query 2 / reference 1 with no change. Writes and returns the JSON."""
    rng = np.random.default_rng(1)
    for name, (h, w) in (("img/train_1.png", (30, 40)), ("img/train_small.png", (10, 20))):
        write_image(root / name, rng.integers(0, 256, (h, w, 3), dtype=np.uint8))
    data["info"]["version"] = "1.3"
    train = {"session": "SP", "place": 9, "role": "train"}
    data["images"] += [
        {"id": 2, "file_name": "img/train_1.png", "width": 40, "height": 30, **train},
        {"id": 3, "file_name": "img/train_small.png", "width": 20, "height": 10, **train},
    ]
    mask = np.zeros((30, 40), bool)
    mask[10:12, 21:24] = True
    data["train_pairs"] = [
        {
            "id": 1,
            "query_id": 1,
            "reference_id": 2,
            "changes": [
                {"id": 1, "category_id": 1, "bbox": [2, 3, 10, 8], "area": 80.0, "change": "appeared"},
                {
                    "id": 2,
                    "category_id": 2,
                    "bbox": [20.0, 10.0, 5.0, 5.0],
                    "area": 6.0,
                    "change": "changed",
                    "segmentation": rle_encode(mask),
                },
            ],
        },
        {"id": 2, "query_id": 2, "reference_id": 1, "changes": []},
    ]
    (root / "annotations.json").write_text(json.dumps(data), encoding="utf-8")
    return data


@pytest.fixture
def small_benchmark(tmp_path: Path) -> Path:
    root = tmp_path / "small"
    write_small_benchmark(root)
    return root


@pytest.fixture(scope="session")
def tiny_benchmark(tmp_path_factory: pytest.TempPathFactory):
    """The tiny synthetic preset, generated once per test session into a temporary folder."""
    from helpers import compose
    from omegaconf import OmegaConf

    from lcdicd_zoo.data.synthetic import SyntheticConfig, generate_benchmark

    gen = OmegaConf.to_container(compose("eval", ["data=synthetic_tiny"]).data.generator, resolve=True)
    return generate_benchmark(SyntheticConfig.from_dict(gen), tmp_path_factory.mktemp("tiny"))


def write_real_pairs(src: Path, train_pairs: bool = True, seed: int = 0) -> None:
    """The issue-25 fixture: change pairs as a public dataset ships them (LEVIR-CD / WHU-CD as BIT-CD
    and open-cd lay them out): ``A/``, ``B/``, ``label/`` and ``list/{train,val,test}.txt``, no object
    boxes, no place seen twice. Each pair is its own scene (smooth random colours at 48x64, one test
    pair at 40x56: sizes differ across pairs); B is A with a brighter cast (another day) and one
    changed rectangle (a new colour), the label white there. Test pairs t0..t5 (list/test.txt); with
    ``train_pairs`` also train pairs r0..r3 (list/train.txt) and r4 (list/val.txt)."""
    rng = np.random.default_rng(seed)
    names = [f"t{i}" for i in range(6)] + ([f"r{i}" for i in range(5)] if train_pairs else [])
    for d in ("A", "B", "label", "list"):
        (src / d).mkdir(parents=True, exist_ok=True)
    for k, name in enumerate(names):
        h, w = (40, 56) if name == "t5" else (48, 64)
        coarse = rng.integers(0, 256, (h // 8, w // 8, 3)).astype(np.float32)
        a = np.kron(coarse, np.ones((8, 8, 1), np.float32))  # blocks: a scene, not noise
        a = np.clip(a + rng.normal(0, 6, a.shape), 0, 255)
        b = np.clip(a * 1.1 + 8, 0, 255)
        y, x = 4 + (k * 7) % (h - 20), 6 + (k * 11) % (w - 24)
        b[y : y + 12, x : x + 16] = rng.integers(0, 256, 3)
        label = np.zeros((h, w), np.uint8)
        label[y : y + 12, x : x + 16] = 255
        write_image(src / "A" / f"{name}.png", a.astype(np.uint8))
        write_image(src / "B" / f"{name}.png", b.astype(np.uint8))
        write_image(src / "label" / f"{name}.png", np.repeat(label[..., None], 3, axis=2))
    split = {"test": names[:6], "train": names[6:10], "val": names[10:]}
    for s, members in split.items():
        (src / "list" / f"{s}.txt").write_text("".join(f"{n}.png\n" for n in members))


@pytest.fixture(scope="session")
def real_pairs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """:func:`write_real_pairs` converted by ``convert pairs`` (A/B/label detected): a format-v1
    folder of 6 map / query pairs and 5 train pairs, whose train images have no place and no boxes."""
    from helpers import compose

    from lcdicd_zoo.commands.convert import run as run_convert

    root = tmp_path_factory.mktemp("real_pairs")
    write_real_pairs(root / "src")
    src, dst = root / "src", root / "bench"
    cfg = compose("convert", ["converter=pairs", f"convert.src={src}", f"convert.dst={dst}",
                              f"output_dir={root / 'run'}"])  # fmt: skip
    run_convert(cfg)
    return dst
