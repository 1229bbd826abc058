"""Format 1.1: the change kind ``changed``, ``segmentation``, LCD-only benchmarks; 1 still reads."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import write_small_benchmark

from lcdicd_zoo.data.format_v1 import FormatError, load_benchmark, required_version, write_benchmark
from lcdicd_zoo.data.masks import rle_encode


def _write(root: Path, data: dict) -> Path:
    (root / "annotations.json").write_text(json.dumps(data), encoding="utf-8")
    return root


def _v11(data: dict) -> dict:
    """The small benchmark as 1.1: annotation 1 'changed' with a mask inside its box [2, 3, 10, 8]."""
    d = copy.deepcopy(data)
    d["info"]["version"] = "1.1"
    m = np.zeros((30, 40), bool)
    m[4:9, 3:10] = True  # rows 4..8, columns 3..9: inside columns 2..11, rows 3..10
    d["annotations"][0]["change"] = "changed"
    d["annotations"][0]["segmentation"] = rle_encode(m)
    return d


def test_version_1_1_reads_and_round_trips(tmp_path: Path) -> None:
    root = tmp_path / "b"
    data = write_small_benchmark(root)
    _write(root, _v11(data))
    bench = load_benchmark(root)
    ann = bench.annotations_of(20)[0]
    assert ann.change == "changed" and ann.segmentation["size"] == [30, 40]
    copy_ = write_benchmark(bench, tmp_path / "copy")
    assert copy_ == bench and copy_.info["version"] == "1.1"


def test_version_1_still_reads_and_writers_keep_the_lowest_version(tmp_path: Path) -> None:
    """A folder using no 1.1 addition reads as before and is written back as version 1."""
    root = tmp_path / "b"
    write_small_benchmark(root)
    bench = load_benchmark(root)
    assert bench.info["version"] == "1" and bench.changes_annotated
    assert required_version(bench.info, bench.annotations) == "1"
    assert required_version({"changes_annotated": False}, []) == "1.1"


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d["info"].update(version="1"), r"unknown change kind 'changed'.*needs info.version '1.1'"),
        (lambda d: d["info"].update(version="2"), r"info.version is '2'"),
        (
            lambda d: d["annotations"][0]["segmentation"].update(size=[30, 41]),
            r"annotations\[0\] \(id=1\), field 'segmentation': RLE 'size' is \[30, 41\]",
        ),
        (
            lambda d: d["annotations"][0].update(segmentation=rle_encode(np.eye(30, 40, dtype=bool))),
            r"field 'segmentation': its pixels span columns 0..29, rows 0..29, outside the bbox",
        ),
        (
            lambda d: d["annotations"][0].update(segmentation=rle_encode(np.zeros((30, 40), bool))),
            r"field 'segmentation': holds no pixel",
        ),
        (
            lambda d: d["info"].update(changes_annotated=False),
            r"LCD-only benchmark\) but there are 3 annotations",
        ),
        (lambda d: d["info"].update(changes_annotated="no"), r"changes_annotated must be true or false"),
    ],
)
def test_bad_1_1_content_is_refused_with_file_record_and_field(tmp_path: Path, mutate, message: str) -> None:
    root = tmp_path / "b"
    data = _v11(write_small_benchmark(root))
    mutate(data)
    with pytest.raises(FormatError, match=message):
        load_benchmark(_write(root, data))


def test_version_1_refuses_segmentation(tmp_path: Path) -> None:
    root = tmp_path / "b"
    data = _v11(write_small_benchmark(root))
    data["info"]["version"] = "1"
    data["annotations"][0]["change"] = "appeared"
    with pytest.raises(FormatError, match=r"field 'segmentation': needs info.version '1.1'"):
        load_benchmark(_write(root, data))


def test_lcd_only_benchmark_reads(tmp_path: Path) -> None:
    root = tmp_path / "b"
    data = write_small_benchmark(root)
    data["info"].update(version="1.1", changes_annotated=False)
    data["annotations"] = []
    bench = load_benchmark(_write(root, data))
    assert not bench.changes_annotated and len(bench.pairs) == 2
