"""Format 1.3: train pairs (two train images of one size and their changes); older files still read."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import add_train_pairs, write_small_benchmark

from lcdicd_zoo.data.format_v1 import (
    Annotation,
    FormatError,
    TrainPair,
    load_benchmark,
    required_version,
    write_benchmark,
)
from lcdicd_zoo.data.masks import changes_mask, rle_encode
from lcdicd_zoo.data.summary import report_text
from lcdicd_zoo.evaluation.metrics.regions import query_truth


def _v13(root: Path) -> dict:
    return add_train_pairs(root, write_small_benchmark(root))


def test_train_pairs_read_and_round_trip(tmp_path: Path) -> None:
    root = tmp_path / "b"
    _v13(root)
    bench = load_benchmark(root)
    assert bench.info["version"] == "1.3"
    one, two = bench.train_pairs
    assert (one.id, one.query_id, one.reference_id) == (1, 1, 2) and two.changes == ()
    appeared, changed = one.changes
    assert appeared == Annotation(1, 1, 1, (2.0, 3.0, 10.0, 8.0), 80.0, "appeared")
    assert changed.change == "changed" and changed.image_id == 1 and changed.segmentation["size"] == [30, 40]
    copy_ = write_benchmark(bench, tmp_path / "copy")
    assert copy_ == bench and copy_.info["version"] == "1.3"
    assert required_version(bench.info, bench.annotations, bench.train_pairs) == "1.3"
    # a train pair is content: equality sees it
    less = copy.copy(copy_)
    less.train_pairs = copy_.train_pairs[:1]
    assert less != bench


def test_files_without_train_pairs_are_written_as_before(tmp_path: Path) -> None:
    """A benchmark without train pairs keeps its version and gets no ``train_pairs`` key: its
    annotations.json is what the writer wrote before 1.3."""
    root = tmp_path / "b"
    write_small_benchmark(root)
    bench = write_benchmark(load_benchmark(root), tmp_path / "copy")
    written = json.loads((tmp_path / "copy" / "annotations.json").read_text())
    assert bench.info["version"] == "1" and "train_pairs" not in written and bench.train_pairs == []
    assert list(written) == ["info", "images", "categories", "annotations", "pairs"]


def test_train_pair_mask_hand_worked(tmp_path: Path) -> None:
    """Pair 1's mask: the box [2, 3, 10, 8] holds columns ceil(1.5)=2 .. ceil(11.5)-1=11 and rows
    ceil(2.5)=3 .. ceil(10.5)-1=10 (80 pixels); the 'changed' object is its segmentation, not its box
    [20, 10, 5, 5]: rows 10..11, columns 21..23 (6 pixels). 86 pixels in all; pair 2 has none."""
    root = tmp_path / "b"
    _v13(root)
    bench = load_benchmark(root)
    want = np.zeros((30, 40), bool)
    want[3:11, 2:12] = True
    want[10:12, 21:24] = True
    got = bench.train_pair_mask(bench.train_pairs[0])
    assert got.dtype == bool and got.shape == (30, 40) and got.sum() == 86
    np.testing.assert_array_equal(got, want)
    assert not bench.train_pair_mask(bench.train_pairs[1]).any()


def test_changes_mask_is_the_query_ground_truth_rule(tmp_path: Path) -> None:
    """The helper a train pair's mask uses gives a query's ground-truth union (evaluation/metrics/regions.py)
    on the small benchmark's queries, fractional boxes and a segmentation included."""
    root = tmp_path / "b"
    data = write_small_benchmark(root)
    data["info"]["version"] = "1.1"
    m = np.zeros((30, 40), bool)
    m[4:9, 3:10] = True
    data["annotations"][0].update(change="changed", segmentation=rle_encode(m))
    (root / "annotations.json").write_text(json.dumps(data), encoding="utf-8")
    bench = load_benchmark(root)
    for q in bench.by_role("query"):
        got = changes_mask(bench.annotations_of(q.id), q.height, q.width)
        assert torch.equal(torch.from_numpy(got), query_truth(bench, q.id).union)


def _pair(index: int, **fields):
    return lambda d: d["train_pairs"][index].update(fields)


def _change(index: int, **fields):
    return lambda d: d["train_pairs"][0]["changes"][index].update(fields)


def _mask(rows: slice, cols: slice) -> dict:
    m = np.zeros((30, 40), bool)
    m[rows, cols] = True
    return rle_encode(m)


P0 = r"train_pairs\[0\] \(id=1\)"
C1 = P0 + r", changes\[1\] \(id=2\)"


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        # the three: a map image, images of two sizes, a segmentation outside its box
        (
            _pair(0, reference_id=10),
            P0 + r", field 'reference_id': image 10 has role 'map'; a train pair joins two",
        ),
        (_pair(0, query_id=20), P0 + r", field 'query_id': image 20 has role 'query'"),
        (
            _pair(0, reference_id=3),
            P0 + r", field 'reference_id': image 3 is 20x10, the query 1 40x30; a train pair's two images "
            r"have one size",
        ),
        (
            _change(1, segmentation=_mask(slice(10, 12), slice(18, 24))),
            C1 + r", field 'segmentation': its pixels span columns 18..23, rows 10..11, outside the bbox "
            r"\[20.0, 10.0, 5.0, 5.0\]",
        ),
        # the other rules
        (_pair(0, reference_id=99), P0 + r", field 'reference_id': no image with id 99"),
        (_pair(0, reference_id=1), P0 + r", field 'reference_id': image 1 is also the pair's query"),
        (_pair(1, id=1), r"train_pairs\[1\] \(id=1\), field 'id': duplicate train pair id 1"),
        (
            _pair(1, query_id=1, reference_id=2),
            r"train_pairs\[1\] \(id=2\), field 'reference_id': query 1 and "
            r"reference 2 already form train_pairs\[0\]",
        ),
        (_pair(0, changes={}), P0 + r", field 'changes': expected list"),
        (lambda d: d["train_pairs"][0].pop("changes"), P0 + r", field 'changes': missing key"),
        (_change(1, id=1), C1.replace("id=2", "id=1") + r", field 'id': duplicate train-pair change id 1"),
        (_change(1, change=None), C1 + r", field 'change': expected str, got None"),
        (_change(1, change="moved"), C1 + r", field 'change': unknown change kind 'moved'"),
        (_change(1, category_id=7), C1 + r", field 'category_id': no category with id 7"),
        (_change(1, image_id=1), C1 + r", field 'image_id': a train pair's change lies in the pair's query"),
        (
            _change(1, bbox=[30, 10, 15, 5]),
            C1 + r", field 'bbox': box \[30, 10, 15, 5\] lies outside image 1 \(40x30\)",
        ),
        (
            _change(1, segmentation=_mask(slice(0, 0), slice(0, 0))),
            C1 + r", field 'segmentation': holds no pixel",
        ),
        (lambda d: d.update(train_pairs={}), r"top-level key 'train_pairs' must be a list"),
        (lambda d: d["info"].update(version="1.2"), r"top-level key 'train_pairs' needs info.version '1.3'"),
    ],
)
def test_bad_train_pairs_are_refused_naming_file_record_and_field(
    tmp_path: Path, mutate, message: str
) -> None:
    root = tmp_path / "b"
    data = _v13(root)
    mutate(data)
    (root / "annotations.json").write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(FormatError, match=message) as info:
        load_benchmark(root)
    assert str(info.value).startswith(str(root / "annotations.json") + ": ")
    assert "\n" not in str(info.value)


def test_writer_refuses_a_train_pair_it_could_not_read_back(tmp_path: Path) -> None:
    root = tmp_path / "b"
    _v13(root)
    bench = load_benchmark(root)
    bench.train_pairs = [TrainPair(1, 1, 10)]  # a map image
    with pytest.raises(FormatError, match=r"train_pairs\[0\] \(id=1\), field 'reference_id'"):
        write_benchmark(bench, tmp_path / "copy")
    assert not (tmp_path / "copy" / "annotations.json").exists()


def test_summary_counts_train_pairs_per_season_pairing(tmp_path: Path) -> None:
    """Pair 1 is WI (train image 1) -> SP (image 2) with 2 changes, pair 2 SP -> WI with none."""
    root = tmp_path / "b"
    _v13(root)
    text = report_text(load_benchmark(root), "here")
    assert "- train pairs: 2; their changed objects: 2" in text
    table = text.split("**Train pairs per season pairing (query -> reference): pairs / changed objects**")[1]
    rows = {
        line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
        for line in table.strip().split("\n\n")[0].splitlines()[2:]
    }
    cols = [c.strip() for c in table.strip().splitlines()[0].split("|")[2:-1]]
    assert rows["WI"][cols.index("SP")] == "1 / 2" and rows["SP"][cols.index("WI")] == "1 / 0"
