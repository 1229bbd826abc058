"""Format v1: reading, every bad-input case (error names file, record, field), and the writer round-trip."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import write_small_benchmark

from lcdicd_zoo.data.format_v1 import (
    Benchmark,
    FormatError,
    load_benchmark,
    make_benchmark,
    write_annotations,
    write_benchmark,
)


def test_reads_small_benchmark(small_benchmark: Path) -> None:
    b = load_benchmark(small_benchmark)
    assert [im.id for im in b.by_role("map")] == [10, 11, 12]
    assert b.reference_of(20) == 10 and b.reference_of(21) == 11
    assert [a.id for a in b.annotations_of(20)] == [1, 2]
    assert b.annotations_of(10) == []
    assert b.category_name(2) == "poster"
    assert b.annotations_of(20)[1].xyxy == (20.0, 5.5, 35.5, 15.5)
    img = b.load_image(20)
    assert img.shape == (30, 40, 3) and img.dtype == np.uint8


def test_round_trip_read_write_read(small_benchmark: Path, tmp_path: Path) -> None:
    b = load_benchmark(small_benchmark)
    out = tmp_path / "export"
    b2 = write_benchmark(b, out)
    assert b2 == b and b2.root == out
    for im in b.images:  # image bytes are copied, not re-encoded
        assert (out / im.file_name).read_bytes() == (small_benchmark / im.file_name).read_bytes()
    # Writing in place keeps the content too.
    assert write_benchmark(b2, out) == b


def test_equality_sees_content_changes(small_benchmark: Path) -> None:
    b = load_benchmark(small_benchmark)
    other = make_benchmark(b.root, b.info, b.images, b.categories, b.annotations[:-1], b.pairs)
    assert other != b


def test_clipping_within_tolerance(tmp_path: Path) -> None:
    """A box sticking out by <= 1 px (warp rounding) is clipped to the image, not refused."""
    data = write_small_benchmark(tmp_path)
    data["annotations"][0]["bbox"] = [-0.5, 25.0, 10.0, 5.8]  # y1 = 30.8 > 30 by 0.8
    (tmp_path / "annotations.json").write_text(json.dumps(data))
    a = load_benchmark(tmp_path).annotations[0]
    assert a.bbox == pytest.approx((0.0, 25.0, 9.5, 5.0))


def _bad(tmp_path: Path, mutate) -> str:
    data = write_small_benchmark(tmp_path)
    mutate(data)
    (tmp_path / "annotations.json").write_text(json.dumps(data))
    with pytest.raises(FormatError) as info:
        load_benchmark(tmp_path)
    return str(info.value)


def _set(section: str, index: int, key: str, value):
    def f(d):
        d[section][index][key] = value

    return f


def _delete(section: str, index: int, key: str):
    def f(d):
        del d[section][index][key]

    return f


def _append(section: str, record: dict):
    def f(d):
        d[section].append(copy.deepcopy(record))

    return f


BAD_CASES = {
    # name: (mutation, substrings the message must hold)
    "duplicate image id": (_set("images", 2, "id", 10), ["images[2]", "'id'", "duplicate image id 10"]),
    "unknown role": (_set("images", 0, "role", "database"), ["images[0]", "'role'", "database"]),
    "missing key": (_delete("images", 3, "session"), ["images[3]", "'session'", "missing key"]),
    "wrong type": (_set("images", 1, "width", "40"), ["images[1]", "'width'", "expected int"]),
    "bool as int": (_set("images", 1, "height", True), ["images[1]", "'height'"]),
    "non-positive size": (_set("images", 1, "height", 0), ["images[1]", "'height'", "positive"]),
    "absolute file name": (_set("images", 1, "file_name", "/etc/passwd"), ["images[1]", "'file_name'"]),
    "dangling annotation image": (
        _set("annotations", 0, "image_id", 99),
        ["annotations[0]", "'image_id'", "99"],
    ),
    "annotation on map image": (
        _set("annotations", 0, "image_id", 10),
        ["annotations[0]", "'image_id'", "role 'map'"],
    ),
    "dangling category": (_set("annotations", 1, "category_id", 7), ["annotations[1]", "'category_id'", "7"]),
    "duplicate annotation id": (_set("annotations", 1, "id", 1), ["annotations[1]", "'id'", "duplicate"]),
    "zero box width": (
        _set("annotations", 0, "bbox", [2, 3, 0, 8]),
        ["annotations[0]", "'bbox'", "positive"],
    ),
    "negative box height": (_set("annotations", 0, "bbox", [2, 3, 4, -1]), ["annotations[0]", "'bbox'"]),
    "box outside image": (
        _set("annotations", 0, "bbox", [35, 3, 10, 8]),
        ["annotations[0]", "'bbox'", "outside"],
    ),
    "box of 3 numbers": (
        _set("annotations", 0, "bbox", [1, 2, 3]),
        ["annotations[0]", "'bbox'", "4 numbers"],
    ),
    "unknown change kind": (
        _set("annotations", 2, "change", "moved"),
        ["annotations[2]", "'change'", "moved"],
    ),
    "missing area": (_delete("annotations", 2, "area"), ["annotations[2]", "'area'", "missing key"]),
    "query without pair": (lambda d: d["pairs"].pop(1), ["id=21", "no entry in 'pairs'"]),
    "query with two pairs": (
        _append("pairs", {"query_id": 20, "reference_id": 12}),
        ["pairs[2]", "'query_id'", "already has a pair"],
    ),
    "pair reference not a map image": (
        _set("pairs", 0, "reference_id", 21),
        ["pairs[0]", "'reference_id'", "expected 'map'"],
    ),
    "pair query not a query": (
        _set("pairs", 0, "query_id", 11),
        ["pairs[0]", "'query_id'", "expected 'query'"],
    ),
    "dangling pair reference": (
        _set("pairs", 1, "reference_id", 1234),
        ["pairs[1]", "'reference_id'", "1234"],
    ),
    "missing section": (lambda d: d.pop("pairs"), ["top-level key 'pairs'"]),
    "wrong version": (lambda d: d["info"].update(version="2"), ["info.version"]),
    "record not an object": (lambda d: d["categories"].append(3), ["categories[2]", "must be an object"]),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_annotations_name_file_record_field(tmp_path: Path, case: str) -> None:
    mutate, expected = BAD_CASES[case]
    message = _bad(tmp_path, mutate)
    assert str(tmp_path / "annotations.json") in message
    for part in expected:
        assert part in message, f"{case}: {part!r} not in {message!r}"


def test_missing_image_file(small_benchmark: Path) -> None:
    (small_benchmark / "img/map_1.png").unlink()
    with pytest.raises(FormatError, match=r"map_1\.png: image file missing.*id=11.*file_name"):
        load_benchmark(small_benchmark)


def test_undecodable_image_file(small_benchmark: Path) -> None:
    (small_benchmark / "img/query_0.png").write_bytes(b"not a png at all")
    with pytest.raises(FormatError, match=r"query_0\.png: image file cannot be decoded.*id=20"):
        load_benchmark(small_benchmark)


def test_image_size_mismatch(tmp_path: Path) -> None:
    data = write_small_benchmark(tmp_path)
    data["images"][2]["width"] = 41
    (tmp_path / "annotations.json").write_text(json.dumps(data))
    with pytest.raises(FormatError, match=r"id=11.*declared 41x30, file is 40x30"):
        load_benchmark(tmp_path)
    load_benchmark(tmp_path, check_images=False)  # the JSON alone is valid


def test_invalid_json_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(FormatError, match="no annotations.json"):
        load_benchmark(tmp_path)
    (tmp_path / "annotations.json").write_text("{not json")
    with pytest.raises(FormatError, match="invalid JSON"):
        load_benchmark(tmp_path)


def test_writer_refuses_invalid_benchmark(small_benchmark: Path, tmp_path: Path) -> None:
    b = load_benchmark(small_benchmark)
    broken = Benchmark(b.root, b.info, b.images, b.categories, b.annotations, b.pairs[:1])
    with pytest.raises(FormatError, match="no entry in 'pairs'"):
        write_annotations(broken, tmp_path / "out")
    assert not (tmp_path / "out" / "annotations.json").exists()
