"""COCO RLE (compressed and counts), polygons and connected components of :mod:`lcdicd_zoo.data.masks`."""

from __future__ import annotations

import numpy as np
import pytest

from lcdicd_zoo.data.masks import (
    SegmentationError,
    components,
    counts_to_string,
    label_rles,
    mask_counts,
    polygons_to_mask,
    region_mask,
    rle_encode,
    segmentation_mask,
    string_to_counts,
)


def test_rle_counts_and_string_by_hand() -> None:
    """The 5x2 mask with column 0 = (0, 1, 0, 0, 0) and column 1 = (0, 0, 1, 1, 0), read down the
    columns: 0 1 0 0 0 0 0 1 1 0 -> runs [1, 1, 5, 2, 1].
    The string: from the fourth count on, minus the count two before: 1, 1, 5, 2 - 1 = 1, 1 - 5 = -4.
    A value in -16..15 is one character chr(48 + (v & 0x1F)): '1', '1', '5', '1', and -4 -> 28 -> 'L'."""
    mask = np.zeros((5, 2), dtype=bool)
    mask[1, 0] = mask[2, 1] = mask[3, 1] = True
    assert mask_counts(mask) == [1, 1, 5, 2, 1]
    assert counts_to_string([1, 1, 5, 2, 1]) == "1151L"
    assert string_to_counts("1151L") == [1, 1, 5, 2, 1]
    assert rle_encode(mask) == {"size": [5, 2], "counts": "1151L"}
    assert (segmentation_mask({"size": [5, 2], "counts": [1, 1, 5, 2, 1]}, 5, 2) == mask).all()
    # a mask starting with a 1 starts with an empty run of zeros
    assert mask_counts(np.array([[1], [0]], dtype=bool)) == [0, 1, 1]


def test_rle_big_counts_round_trip() -> None:
    """Counts past 5 bits take several characters (and negative differences a sign)."""
    counts = [0, 40, 1000, 3, 70000, 5, 1]
    assert string_to_counts(counts_to_string(counts)) == counts


def test_rle_matches_pycocotools() -> None:
    """Random masks: our string is pycocotools' byte for byte and decodes back."""
    coco = pytest.importorskip("pycocotools.mask")
    rng = np.random.default_rng(0)
    for t in range(60):
        h, w = (int(v) for v in rng.integers(1, 30, 2))
        m = rng.random((h, w)) < rng.random()
        if t % 5 == 0:
            m[:] = bool(t % 2)
        ref = coco.encode(np.asfortranarray(m.astype(np.uint8)))
        assert rle_encode(m)["counts"] == ref["counts"].decode()
        assert (segmentation_mask(rle_encode(m), h, w) == m).all()


def test_label_rles_equal_the_rle_of_each_label() -> None:
    """One pass over a label image gives, per label, the RLE of ``labels == k`` (naive reference)."""
    rng = np.random.default_rng(1)
    labels = rng.integers(0, 5, (13, 17))
    ids = [1, 3, 4]
    got = label_rles(labels, ids)
    for k in ids:
        assert got[k] == rle_encode(labels == k)
    with pytest.raises(ValueError, match="do not occur"):
        label_rles(np.zeros((2, 2), int), [7])


def test_polygon_pixel_centres_by_hand() -> None:
    """The square (1, 1)-(4, 3) holds the centres (u + 0.5, v + 0.5) with 1 <= u + 0.5 < 4 and
    1 <= v + 0.5 < 3: columns 1..3, rows 1..2 -> 6 pixels. The triangle (0,0), (4,0), (0,4) holds the
    centres with x + y < 4: row 0 -> u + 0.5 < 3.5 -> u = 0..2 (3 px), row 1 -> u = 0..1, row 2 ->
    u = 0, row 3 -> x < 0.5 -> none: 3 + 2 + 1 = 6 pixels."""
    square = polygons_to_mask([[1, 1, 4, 1, 4, 3, 1, 3]], 5, 6)
    want = np.zeros((5, 6), bool)
    want[1:3, 1:4] = True
    assert (square == want).all()
    tri = polygons_to_mask([[0, 0, 4, 0, 0, 4]], 5, 6)
    assert tri.sum() == 6 and tri[0, :3].all() and tri[1, :2].all() and tri[2, 0] and not tri[3].any()
    both = segmentation_mask([[1, 1, 4, 1, 4, 3, 1, 3], [0, 0, 4, 0, 0, 4]], 5, 6)
    assert (both == (square | tri)).all()


def _near_boundary(poly: list[float], h: int, w: int, d: float) -> np.ndarray:
    """Pixels whose centre lies within ``d`` of the polygon's outline (naive, per edge)."""
    pts = np.asarray(poly).reshape(-1, 2)
    yy, xx = np.mgrid[0:h, 0:w] + 0.5
    out = np.zeros((h, w), bool)
    for (x0, y0), (x1, y1) in zip(pts, np.roll(pts, -1, axis=0), strict=True):
        dx, dy = x1 - x0, y1 - y0
        t = np.clip(((xx - x0) * dx + (yy - y0) * dy) / max(dx * dx + dy * dy, 1e-12), 0, 1)
        out |= np.hypot(xx - x0 - t * dx, yy - y0 - t * dy) <= d
    return out


def test_polygons_match_pycocotools_on_random_triangles() -> None:
    """Both rasterise the same polygons; they may differ only on pixels whose centre is within a
    pixel of the outline (pycocotools rasterises edges its own way)."""
    coco = pytest.importorskip("pycocotools.mask")
    rng = np.random.default_rng(2)
    for _ in range(30):
        poly = [float(v) for v in rng.uniform(0, 20, 6).round(2)]
        ours = polygons_to_mask([poly], 20, 20)
        ref = coco.decode(coco.merge(coco.frPyObjects([poly], 20, 20))).astype(bool)
        assert not ((ours != ref) & ~_near_boundary(poly, 20, 20, 1.0)).any()


def test_bad_segmentations_are_refused() -> None:
    with pytest.raises(SegmentationError, match="size"):
        segmentation_mask({"size": [4, 4], "counts": [16]}, 4, 5)
    with pytest.raises(SegmentationError, match="sum to 15"):
        segmentation_mask({"size": [4, 4], "counts": [15]}, 4, 4)
    with pytest.raises(SegmentationError, match="polygon 0"):
        segmentation_mask([[1, 2, 3]], 4, 4)
    with pytest.raises(SegmentationError, match="or a non-empty list of polygons"):
        segmentation_mask("abc", 4, 4)


def test_region_is_the_mask_or_the_box() -> None:
    """No segmentation: the box [1, 0, 2, 2] holds columns 1..2, rows 0..1."""
    box = region_mask(None, (1.0, 0.0, 2.0, 2.0), 3, 4)
    assert box.sum() == 4 and box[0:2, 1:3].all()
    m = np.zeros((3, 4), bool)
    m[2, 3] = True
    assert (region_mask(rle_encode(m), (3.0, 2.0, 1.0, 1.0), 3, 4) == m).all()


def test_components_8_and_4_connected() -> None:
    """Two pixels touching at a corner are one component with 8-connectivity, two with 4."""
    m = np.zeros((4, 4), bool)
    m[0, 0] = m[1, 1] = True
    m[3, 2:4] = True
    n8, lab8, st8 = components(m, 8)
    n4, _, _ = components(m, 4)
    assert (n8, n4) == (2, 3)
    assert sorted(st8[:, 4].tolist()) == [2, 2] and lab8[0, 0] == lab8[1, 1] != 0
    assert sorted(map(tuple, st8[:, :4].tolist())) == [(0, 0, 2, 2), (2, 3, 2, 1)]
