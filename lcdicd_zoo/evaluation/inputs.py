"""Input checks shared by the protocol functions, and adapters from a Benchmark to plain tensors.

Every check raises :class:`ProtocolInputError` (a ``ValueError``) that names the query image id and
what is wrong: a map that cannot be scored is refused, never ranked.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.errors import UserError

if TYPE_CHECKING:
    from lcdicd_zoo.data.format_v1 import Benchmark


class ProtocolInputError(UserError, ValueError):
    """A LoC map, box set or query set that the evaluation protocol cannot score."""


def as_loc_map(query_id: int, loc: Any, expected_hw: tuple[int, int] | None = None) -> Tensor:
    """Check a LoC map and return it as a floating tensor of shape (H, W) (no copy when already one).

    Refused: not 2-D, empty, a shape other than ``expected_hw`` (the query's native (H, W)), any NaN
    or +-inf. Integer and bool maps are converted to float64 (exact); half precision to float32.
    """
    if isinstance(loc, np.ndarray):
        loc = torch.from_numpy(loc)
    if not isinstance(loc, Tensor):
        raise ProtocolInputError(f"query {query_id}: LoC map must be a tensor, got {type(loc).__name__}")
    if loc.dim() != 2:
        raise ProtocolInputError(
            f"query {query_id}: LoC map must be 2-D (H, W), got shape {tuple(loc.shape)}"
        )
    if loc.numel() == 0:
        raise ProtocolInputError(f"query {query_id}: LoC map is empty (shape {tuple(loc.shape)})")
    if expected_hw is not None and tuple(loc.shape) != tuple(expected_hw):
        raise ProtocolInputError(
            f"query {query_id}: LoC map has shape {tuple(loc.shape)} (H, W), but the query image is "
            f"{expected_hw[0]}x{expected_hw[1]} (H x W); produce or resize it at the query's native size"
        )
    if loc.dtype in (torch.float16, torch.bfloat16):
        loc = loc.float()
    elif not loc.is_floating_point():
        loc = loc.to(torch.float64)
    # min/max propagate NaN, so two cheap reductions decide finiteness; counts only on failure.
    lo, hi = torch.aminmax(loc)
    if not (torch.isfinite(lo) and torch.isfinite(hi)):
        n_nan = int(torch.isnan(loc).sum())
        n_inf = int(torch.isinf(loc).sum())
        raise ProtocolInputError(
            f"query {query_id}: LoC map has non-finite values ({n_nan} NaN, {n_inf} inf of {loc.numel()} "
            f"pixels); a map with NaN/inf cannot be ranked"
        )
    return loc


def as_boxes(query_id: int, boxes: Any, height: int, width: int) -> Tensor:
    """Check a query's boxes (COCO ``[x, y, w, h]``, float pixels); return them as float64 (n, 4).

    Refused: not (n, 4), non-finite, ``w <= 0`` or ``h <= 0``, or a box that does not overlap the image
    with positive area. Boxes partly outside are allowed (the pixel rule clips them).
    """
    if isinstance(boxes, np.ndarray):
        boxes = torch.from_numpy(boxes)
    elif not isinstance(boxes, Tensor):
        boxes = torch.as_tensor(boxes, dtype=torch.float64)
    boxes = boxes.to(torch.float64)
    if boxes.numel() == 0:
        return boxes.reshape(0, 4)
    if boxes.dim() != 2 or boxes.shape[1] != 4:
        raise ProtocolInputError(
            f"query {query_id}: boxes must have shape (n, 4) [x, y, w, h], got {tuple(boxes.shape)}"
        )
    if not bool(torch.isfinite(boxes).all()):
        raise ProtocolInputError(f"query {query_id}: boxes contain non-finite values")
    x, y, w, h = boxes.unbind(1)
    bad = (w <= 0) | (h <= 0) | (x >= width) | (y >= height) | (x + w <= 0) | (y + h <= 0)
    if bool(bad.any()):
        i = int(bad.nonzero()[0, 0])
        raise ProtocolInputError(
            f"query {query_id}: box {i} {boxes[i].tolist()} is empty or does not overlap the "
            f"{height}x{width} (H x W) image"
        )
    return boxes


def check_query_sets(loc_ids: Iterable[int], box_ids: Iterable[int]) -> list[int]:
    """The evaluated query ids (sorted): those of the LoC maps, which must equal those of the boxes."""
    loc_set, box_set = set(loc_ids), set(box_ids)
    if not loc_set:
        raise ProtocolInputError("no queries to evaluate: the set of LoC maps is empty")
    if loc_set != box_set:
        no_boxes = sorted(loc_set - box_set)[:5]
        no_map = sorted(box_set - loc_set)[:5]
        raise ProtocolInputError(
            "LoC maps and boxes must cover the same queries (pass an empty (0, 4) tensor for a query "
            f"without changes): queries with a map but no box entry {no_boxes}, with boxes but no map "
            f"{no_map}"
        )
    return sorted(loc_set)


def check_fractions(fractions: Sequence[float]) -> tuple[float, ...]:
    """Top-X percentages: a non-empty sequence of distinct numbers in [0, 100]."""
    fr = tuple(fractions)
    if not fr or len(set(fr)) != len(fr) or any(not (0 <= float(x) <= 100) for x in fr):
        raise ProtocolInputError(f"top-X fractions must be distinct percentages in [0, 100], got {fr}")
    return fr


def check_thresholds(thresholds: Sequence[float]) -> tuple[float, ...]:
    """Success thresholds: a non-empty sequence of distinct numbers in (0, 1]."""
    th = tuple(thresholds)
    if not th or len(set(th)) != len(th) or any(not (0 < float(t) <= 1) for t in th):
        raise ProtocolInputError(f"thresholds must be distinct numbers in (0, 1], got {th}")
    return th


# ------------------------------------------------------------------------------- benchmark adapters


def _query_ids(bench: Benchmark, query_ids: Iterable[int] | None) -> list[int]:
    return [im.id for im in bench.by_role("query")] if query_ids is None else list(query_ids)


def benchmark_boxes(bench: Benchmark, query_ids: Iterable[int] | None = None) -> dict[int, Tensor]:
    """Each query's annotated boxes as a float64 (n, 4) ``[x, y, w, h]`` tensor (all queries by default)."""
    out = {}
    for qid in _query_ids(bench, query_ids):
        anns = bench.annotations_of(qid)
        out[qid] = torch.tensor([a.bbox for a in anns], dtype=torch.float64).reshape(len(anns), 4)
    return out


def benchmark_annotation_ids(
    bench: Benchmark, query_ids: Iterable[int] | None = None
) -> dict[int, list[int]]:
    """Each query's annotation ids, in the row order of :func:`benchmark_boxes`."""
    return {qid: [a.id for a in bench.annotations_of(qid)] for qid in _query_ids(bench, query_ids)}


def benchmark_sizes(bench: Benchmark, query_ids: Iterable[int] | None = None) -> dict[int, tuple[int, int]]:
    """Each query's native size as (H, W)."""
    return {qid: (bench.image(qid).height, bench.image(qid).width) for qid in _query_ids(bench, query_ids)}


def lookup_size(sizes: Mapping[int, tuple[int, int]] | None, query_id: int) -> tuple[int, int] | None:
    """The expected (H, W) of a query, or None when no sizes were given; a missing entry is an error."""
    if sizes is None:
        return None
    if query_id not in sizes:
        raise ProtocolInputError(f"query {query_id}: no image size given for it")
    h, w = sizes[query_id]
    return int(h), int(w)
