"""Change masks: COCO ``segmentation`` (RLE and polygons) to pixel masks and back, and connected components.

Pixel conventions are those of :mod:`lcdicd_zoo.data.boxes`: pixel (u, v) covers [u, u+1) x [v, v+1)
and belongs to a region when its centre (u + 0.5, v + 0.5) does.

- **RLE** (COCO): ``{"size": [h, w], "counts": ...}``; the mask is read in column-major order (down
  the first column, then the next) as alternating runs of 0 and 1, starting with a run of 0 (which may
  be empty). ``counts`` is a list of run lengths (COCO's "uncompressed" RLE) or COCO's compressed
  string (from the fourth count on, each count minus the count two before it; every value written
  as 5-bit groups, least significant first, offset by 48, bit 0x20 = "more follows", bit 0x10 of the
  last group = the sign). Both read; :func:`rle_encode` writes the string.
- **Polygons** (COCO): a list of ``[x0, y0, x1, y1, ...]`` outlines in pixel-edge coordinates; a pixel
  is inside when its centre is inside an outline by the even-odd rule (union over the outlines); a
  centre on a left or top edge is inside, on a right or bottom edge outside, as for boxes.
- **Components**: 8-connected (a pixel touches its 8 neighbours) by default, as in the converters.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import cv2
import numpy as np
import torch

from lcdicd_zoo.data.boxes import box_mask


class SegmentationError(ValueError):
    """A ``segmentation`` value that is not a valid COCO RLE or polygon list for its image."""


# ------------------------------------------------------------------------------------------ RLE strings


def counts_to_string(counts: Sequence[int]) -> str:
    """COCO's compressed RLE string of a list of run lengths (see the module docstring)."""
    out: list[str] = []
    for i, c in enumerate(counts):
        x = int(c) - (int(counts[i - 2]) if i > 2 else 0)
        more = True
        while more:
            group = x & 0x1F
            x >>= 5  # arithmetic shift: a negative x ends at -1
            more = x != -1 if group & 0x10 else x != 0
            out.append(chr(48 + (group | (0x20 if more else 0))))
    return "".join(out)


def string_to_counts(s: str) -> list[int]:
    """The run lengths of a COCO compressed RLE string (inverse of :func:`counts_to_string`)."""
    counts: list[int] = []
    p = 0
    while p < len(s):
        x = k = 0
        more = True
        while more:
            if p >= len(s):
                raise SegmentationError(f"compressed RLE string ends inside a count: {s[:40]!r}")
            c = ord(s[p]) - 48
            if not 0 <= c < 64:
                raise SegmentationError(f"compressed RLE string has an invalid character {s[p]!r}")
            x |= (c & 0x1F) << (5 * k)
            more = bool(c & 0x20)
            p += 1
            k += 1
            if not more and c & 0x10:
                x |= -1 << (5 * k)
        if len(counts) > 2:
            x += counts[-2]
        counts.append(x)
    return counts


# ------------------------------------------------------------------------------------------ RLE masks


def _runs_to_mask(counts: Sequence[int], height: int, width: int) -> np.ndarray:
    c = np.asarray(counts, dtype=np.int64)
    if c.ndim != 1 or (c < 0).any():
        raise SegmentationError("RLE counts must be non-negative run lengths")
    if int(c.sum()) != height * width:
        raise SegmentationError(f"RLE counts sum to {int(c.sum())}, the image has {height}x{width} pixels")
    values = (np.arange(c.size) % 2).astype(bool)  # 0, 1, 0, 1, ...: the first run is of zeros
    return np.repeat(values, c).reshape((height, width), order="F")


def mask_counts(mask: np.ndarray) -> list[int]:
    """COCO run lengths of a bool (H, W) mask (column-major, first run of zeros, possibly empty)."""
    flat = np.asarray(mask, dtype=bool).ravel(order="F")
    edges = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    bounds = np.concatenate([[0], edges, [flat.size]])
    runs = np.diff(bounds)
    if flat.size and flat[0]:
        runs = np.concatenate([[0], runs])
    return [int(r) for r in runs]


def rle_encode(mask: np.ndarray) -> dict[str, Any]:
    """COCO compressed RLE ``{"size": [h, w], "counts": str}`` of a bool (H, W) mask."""
    h, w = mask.shape
    return {"size": [int(h), int(w)], "counts": counts_to_string(mask_counts(mask))}


def label_rles(labels: np.ndarray, ids: Sequence[int]) -> dict[int, dict[str, Any]]:
    """The RLE of ``labels == i`` for each ``i`` in ``ids``, from one pass over the label image.

    The label image is cut once into column-major runs of equal labels; the runs of label ``i`` give
    its counts (gap before each run, run length, tail), so no full-image mask is built per label.
    """
    h, w = labels.shape
    flat = np.asarray(labels).ravel(order="F")
    n = flat.size
    edges = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [n]])
    vals = flat[starts]
    wanted = np.asarray(list(ids), dtype=flat.dtype)
    keep = np.isin(vals, wanted)
    starts, ends, vals = starts[keep], ends[keep], vals[keep]
    order = np.argsort(vals, kind="stable")  # runs of one label stay in image order
    starts, ends, vals = starts[order], ends[order], vals[order]
    first = np.ones(vals.size, dtype=bool)
    first[1:] = vals[1:] != vals[:-1]
    prev_end = np.where(first, 0, np.concatenate([[0], ends[:-1]]))
    pairs = np.stack([starts - prev_end, ends - starts], axis=1)  # (zeros before, ones) per run
    out: dict[int, dict[str, Any]] = {}
    groups = np.split(np.arange(vals.size), np.flatnonzero(first)[1:])
    for g in groups:
        if not g.size:
            continue
        counts = [int(x) for x in pairs[g].ravel()]
        tail = n - int(ends[g[-1]])
        if tail:
            counts.append(tail)
        out[int(vals[g[0]])] = {"size": [int(h), int(w)], "counts": counts_to_string(counts)}
    missing = sorted(set(int(i) for i in wanted) - set(out))
    if missing:
        raise ValueError(f"labels {missing[:5]} do not occur in the label image")
    return out


# -------------------------------------------------------------------------------------------- polygons


def polygons_to_mask(polygons: Sequence[Sequence[float]], height: int, width: int) -> np.ndarray:
    """Bool (H, W): pixels whose centre lies inside any polygon (even-odd rule per polygon).

    Scanline, vectorised over rows and edges: on the line through the row's pixel centres
    (y = v + 0.5) each edge with ``min(y0, y1) <= y < max(y0, y1)`` crosses at ``x``; the parity of
    the crossings at or left of a centre flips at column ``ceil(x - 0.5)``, the first pixel whose
    centre is at or right of ``x``. The flips go into a difference array; parity = cumsum mod 2.
    """
    out = np.zeros((height, width), dtype=bool)
    yc = np.arange(height, dtype=np.float64)[:, None] + 0.5
    for poly in polygons:
        pts = np.asarray(poly, dtype=np.float64).reshape(-1, 2)
        x0, y0 = pts[:, 0][None], pts[:, 1][None]
        x1, y1 = np.roll(pts[:, 0], -1)[None], np.roll(pts[:, 1], -1)[None]
        cross = ((y0 <= yc) & (yc < y1)) | ((y1 <= yc) & (yc < y0))
        with np.errstate(divide="ignore", invalid="ignore"):
            xs = x0 + (yc - y0) * (x1 - x0) / (y1 - y0)
        rows, edges = np.nonzero(cross)
        cols = np.clip(np.ceil(xs[rows, edges] - 0.5), 0, width).astype(np.int64)
        flips = np.zeros((height, width + 1), dtype=np.int64)
        np.add.at(flips, (rows, cols), 1)
        out |= (np.cumsum(flips, axis=1)[:, :width] % 2).astype(bool)
    return out


# -------------------------------------------------------------------------------- segmentation values


def check_segmentation(seg: Any, height: int, width: int) -> str:
    """Check a COCO ``segmentation`` for an image of ``height`` x ``width``; return its kind
    (``"rle"`` or ``"polygons"``) or raise :class:`SegmentationError` saying what is wrong."""
    if isinstance(seg, dict):
        if set(seg) != {"size", "counts"}:
            raise SegmentationError(f"an RLE needs exactly the keys 'size' and 'counts', got {sorted(seg)}")
        size = seg["size"]
        if not (isinstance(size, list) and len(size) == 2 and all(type(v) is int for v in size)):
            raise SegmentationError(f"RLE 'size' must be [height, width], got {size!r}")
        if size != [height, width]:
            raise SegmentationError(f"RLE 'size' is {size}, the image is [height, width] = {[height, width]}")
        counts = seg["counts"]
        if isinstance(counts, list):
            if not all(type(v) is int and v >= 0 for v in counts):
                raise SegmentationError("RLE 'counts' must be non-negative integers or a compressed string")
        elif not isinstance(counts, str):
            raise SegmentationError(f"RLE 'counts' must be a list or a string, got {type(counts).__name__}")
        return "rle"
    if isinstance(seg, list) and seg:
        for i, poly in enumerate(seg):
            ok = isinstance(poly, list) and len(poly) >= 6 and len(poly) % 2 == 0
            if not ok or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in poly):
                raise SegmentationError(
                    f"polygon {i} must be a list of at least 3 points [x0, y0, x1, y1, ...] (numbers)"
                )
            if not np.isfinite(np.asarray(poly, dtype=np.float64)).all():
                raise SegmentationError(f"polygon {i} has a non-finite coordinate")
        return "polygons"
    raise SegmentationError(
        "segmentation must be an RLE {'size': [h, w], 'counts': ...} or a non-empty list of polygons"
    )


def segmentation_mask(seg: Any, height: int, width: int) -> np.ndarray:
    """Bool (H, W) mask of a COCO ``segmentation`` (checked with :func:`check_segmentation`)."""
    if check_segmentation(seg, height, width) == "rle":
        counts = seg["counts"]
        runs = string_to_counts(counts) if isinstance(counts, str) else counts
        return _runs_to_mask(runs, height, width)
    return polygons_to_mask(seg, height, width)


def region_mask(segmentation: Any, bbox: Sequence[float], height: int, width: int) -> np.ndarray:
    """Bool (H, W): an annotation's region, its ``segmentation`` where it has one, else its box
    (COCO ``[x, y, w, h]``, pixel rule of :mod:`.boxes`)."""
    if segmentation is not None:
        return segmentation_mask(segmentation, height, width)
    return box_mask(torch.tensor([list(bbox)], dtype=torch.float64), height, width).numpy()


def changes_mask(annotations: Sequence[Any], height: int, width: int) -> np.ndarray:
    """Bool (H, W): the union of the annotations' regions (objects with ``bbox`` and ``segmentation``,
    e.g. :class:`~lcdicd_zoo.data.format_v1.Annotation`): each one's segmentation where it has one,
    else its box's pixels. The ground-truth rule of a query (``evaluation/metrics/regions.py``) and of a train
    pair (``Benchmark.train_pair_mask``)."""
    boxes = [a.bbox for a in annotations if a.segmentation is None]
    # the boxes in one vectorised union; only the few masks are decoded one by one
    out = box_mask(torch.tensor(boxes, dtype=torch.float64).reshape(-1, 4), height, width).numpy()
    for a in annotations:
        if a.segmentation is not None:
            out |= segmentation_mask(a.segmentation, height, width)
    return out


# ---------------------------------------------------------------------------------------- components


def components(mask: np.ndarray, connectivity: int = 8) -> tuple[int, np.ndarray, np.ndarray]:
    """Connected components of a bool (H, W) mask: ``(n, labels, stats)``.

    ``labels`` is int32 (H, W), 0 = background, 1..n the components (OpenCV's numbering);
    ``stats[k]`` = ``(x, y, w, h, area)`` of component ``k + 1`` in pixels (its tight box).
    """
    if connectivity not in (4, 8):
        raise ValueError(f"connectivity must be 4 or 8, got {connectivity}")
    n, labels, stats, _ = cv2.connectedComponentsWithStats(
        np.ascontiguousarray(mask, dtype=np.uint8), connectivity=connectivity, ltype=cv2.CV_32S
    )
    return n - 1, labels, stats[1:].astype(np.int64)
