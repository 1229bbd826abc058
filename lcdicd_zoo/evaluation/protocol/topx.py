"""The paper's top-X,Y protocol: pool all queries' cells, select the top X %, score each changed object.

Definitions (see also docs/architecture.md):

- T = number of cells of all evaluated queries together (see :mod:`.cells`).
- K(X) = floor(X / 100 * T + 1/2), i.e. X % of T rounded half up, computed exactly (X is read as
  the decimal it prints as), so 0 <= K <= T, K(0) = 0 and K(100) = T.
- One global order of the cells: a random permutation from ``torch.Generator().manual_seed(seed)``,
  then a stable sort by LoC descending. Tied cells therefore keep a seeded random order, so a
  constant map selects random cells (it scores like random, never like an oracle). Top-X selects
  the first K(X) cells of this one order, so the selections of larger X contain those of smaller X.
  Queries are concatenated in ascending id order, so the result does not depend on input order.
- Success of a changed object with box B at (X, θ): ``coverage(B) >= θ`` in ``coverage`` mode,
  ``IoU(B, U) >= θ`` in ``iou`` mode (see :mod:`.boxes` for pixel membership and U).
- top-X,Y accuracy [%] = 100 * detected objects / annotated objects (over all evaluated queries).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Literal, get_args

import torch
from torch import Tensor

from lcdicd_zoo.evaluation.inputs import (
    ProtocolInputError,
    as_boxes,
    as_loc_map,
    check_fractions,
    check_query_sets,
    check_thresholds,
    lookup_size,
)
from lcdicd_zoo.evaluation.protocol.boxes import (
    CONNECTIVITY,
    box_areas,
    box_iou,
    box_pixel_ranges,
    selected_pixels_in_boxes,
)
from lcdicd_zoo.evaluation.protocol.cells import _check_cell_px, cell_scores

FRACTIONS = (5, 10, 15, 20)
THRESHOLDS = (0.5, 0.25)
#: how a change counts as found (``eval.mode``): coverage of its box by the selected cells, or IoU
Mode = Literal["coverage", "iou"]
MODES = get_args(Mode)
_BATCH_ELEMENTS = 1 << 22  # cells x fractions scored per batch (bounds the integral tables' memory)


def num_selected(total_cells: int, fraction: float) -> int:
    """K = floor(X / 100 * T + 1/2) for X = ``fraction`` [%], T = ``total_cells`` (exact arithmetic)."""
    x = Fraction(str(fraction)) if isinstance(fraction, float) else Fraction(fraction)
    if not 0 <= x <= 100:
        raise ValueError(f"top-X fraction must be a percentage in [0, 100], got {fraction!r}")
    return math.floor(x * total_cells / 100 + Fraction(1, 2))


@dataclass(frozen=True)
class CellRanking:
    """Positions of every cell in the global top-X order.

    ``ranks[i]`` has the shape of cell map ``i``; a cell is in the top K(X) iff its rank < ``k[X]``.
    Cells that no requested X can select carry rank ``>= max(k.values())`` (not a full order there).
    """

    ranks: list[Tensor]
    total: int
    k: dict[float, int]

    def selected(self, i: int) -> Tensor:
        """Bool (len(k), h, w): the selected cells of map ``i`` for each X, in the order of ``k``."""
        kk = torch.tensor(list(self.k.values()), dtype=self.ranks[i].dtype)
        return self.ranks[i][None] < kk[:, None, None]


def rank_cells(
    cell_maps: Sequence[Tensor], fractions: Sequence[float] = FRACTIONS, seed: int = 0
) -> CellRanking:
    """Rank the pooled cells of all maps once (seeded tie-breaking) for every top-X fraction.

    Only cells that can be selected are sorted: those with LoC >= the K_max-th largest value (which
    include every cell tied at that cut, so the random tie-break is over all of them). The order of
    ``cell_maps`` is the concatenation order; callers wanting order independence sort them by id.
    """
    fractions = check_fractions(fractions)
    if not cell_maps:
        raise ProtocolInputError("no queries to evaluate: no cell maps given")
    flat = torch.cat([c.reshape(-1) for c in cell_maps])
    if not bool(torch.isfinite(flat).all()):
        bad = next(i for i, c in enumerate(cell_maps) if not bool(torch.isfinite(c).all()))
        raise ProtocolInputError(f"cell map {bad} has non-finite values; it cannot be ranked")
    total = flat.numel()
    k = {x: num_selected(total, x) for x in fractions}
    k_max = max(k.values())
    rank_dtype = torch.int32 if total < 2**31 - 1 else torch.int64
    rank = torch.full((total,), total, dtype=rank_dtype)
    if k_max > 0:
        if k_max < total:
            cut = torch.kthvalue(flat, total - k_max + 1).values  # the K_max-th largest LoC
            candidates = (flat >= cut).nonzero().squeeze(1)
        else:
            candidates = torch.arange(total)
        gen = torch.Generator().manual_seed(int(seed))
        candidates = candidates[torch.randperm(candidates.numel(), generator=gen)]
        order = candidates[torch.sort(flat[candidates], descending=True, stable=True).indices]
        rank[order] = torch.arange(order.numel(), dtype=rank_dtype)
    ranks = list(torch.split(rank, [c.numel() for c in cell_maps]))
    return CellRanking([r.reshape(c.shape) for r, c in zip(ranks, cell_maps, strict=True)], total, k)


def select_top_cells(
    cell_maps: Sequence[Tensor], fractions: Sequence[float] = FRACTIONS, seed: int = 0
) -> dict[float, list[Tensor]]:
    """For each X, the bool cell mask of every map selected by the top-X cut (see :func:`rank_cells`)."""
    ranking = rank_cells(cell_maps, fractions, seed)
    out: dict[float, list[Tensor]] = {x: [] for x in ranking.k}
    for i in range(len(cell_maps)):
        for x, sel in zip(ranking.k, ranking.selected(i), strict=True):
            out[x].append(sel)
    return out


@dataclass
class TopXResult:
    """Top-X,Y accuracy table and per-object results of one protocol run.

    ``accuracy[X][θ]`` is in %. Per-object tensors have one row per annotated object, sorted by
    query id then box row: ``coverage`` and ``iou`` are (n_objects, len(fractions)) float64 (``iou``
    is None in ``coverage`` mode), ``detected`` is (n_objects, len(fractions), len(thresholds)) bool
    and decided by the value of ``mode``. ``box_px`` is area(B) in pixels (see :mod:`.boxes`).
    """

    mode: str
    cell_px: int
    seed: int
    connectivity: int | None
    fractions: tuple[float, ...]
    thresholds: tuple[float, ...]
    n_queries: int
    total_cells: int
    k_cells: dict[float, int]
    accuracy: dict[float, dict[float, float]]
    query_id: Tensor
    object_index: Tensor
    annotation_id: list[int | None]
    boxes: Tensor
    box_px: Tensor
    coverage: Tensor
    iou: Tensor | None
    detected: Tensor

    @property
    def n_objects(self) -> int:
        return int(self.query_id.numel())

    def rows(self) -> list[dict[str, Any]]:
        """Long-format per-object rows (one per object and X) for a CSV writer."""
        out = []
        for j in range(self.n_objects):
            x, y, w, h = self.boxes[j].tolist()
            for a, frac in enumerate(self.fractions):
                row: dict[str, Any] = {
                    "query_id": int(self.query_id[j]),
                    "object_index": int(self.object_index[j]),
                    "annotation_id": self.annotation_id[j],
                    "x": x,
                    "y": y,
                    "w": w,
                    "h": h,
                    "box_px": int(self.box_px[j]),
                    "top_x": frac,
                    "mode": self.mode,
                    "coverage": float(self.coverage[j, a]),
                    "iou": None if self.iou is None else float(self.iou[j, a]),
                }
                for b, th in enumerate(self.thresholds):
                    row[f"detected@{th:g}"] = bool(self.detected[j, a, b])
                out.append(row)
        return out

    def summary(self) -> dict[str, Any]:
        """JSON-ready scalars and the accuracy table (keys as strings)."""
        return {
            "mode": self.mode,
            "cell_px": self.cell_px,
            "seed": self.seed,
            "connectivity": self.connectivity,
            "fractions": list(self.fractions),
            "thresholds": list(self.thresholds),
            "n_queries": self.n_queries,
            "n_objects": self.n_objects,
            "total_cells": self.total_cells,
            "k_cells": {f"{x:g}": k for x, k in self.k_cells.items()},
            "accuracy": {f"{x:g}": {f"{t:g}": a for t, a in row.items()} for x, row in self.accuracy.items()},
        }


@dataclass
class _Query:
    height: int
    width: int
    cells: Tensor
    boxes: Tensor
    annotation_ids: list[int | None]


@dataclass
class TopXAccumulator:
    """Streaming top-X evaluation: :meth:`add` one query's LoC map as it arrives (it is pooled to its
    cell grid at once and dropped, so memory holds only cell grids and boxes), then :meth:`result`.

    Maps are validated by the caller (the engine, or :func:`evaluate_topx`) with
    :func:`~lcdicd_zoo.evaluation.inputs.as_loc_map`; boxes are checked here."""

    cell_px: int = 10
    fractions: Sequence[float] = FRACTIONS
    thresholds: Sequence[float] = THRESHOLDS
    mode: str = "coverage"
    seed: int = 0
    connectivity: int = CONNECTIVITY
    _queries: dict[int, _Query] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        self.cell_px = _check_cell_px(self.cell_px)
        self.fractions = check_fractions(self.fractions)
        self.thresholds = check_thresholds(self.thresholds)
        if self.mode not in MODES:
            raise ProtocolInputError(f"unknown protocol mode {self.mode!r}; expected one of {MODES}")
        if self.connectivity not in (4, 8):
            raise ProtocolInputError(f"connectivity must be 4 or 8, got {self.connectivity!r}")

    def add(
        self,
        query_id: int,
        loc: Tensor,
        boxes: Tensor,
        *,
        annotation_ids: Sequence[int] | None = None,
    ) -> None:
        """Pool one query's LoC map, validated by the caller (the engine): (H, W), floating, finite."""
        if query_id in self._queries:
            raise ProtocolInputError(f"query {query_id}: added twice")
        height, width = loc.shape
        b = as_boxes(query_id, boxes, height, width)
        ids: list[int | None] = [None] * b.shape[0] if annotation_ids is None else list(annotation_ids)
        if len(ids) != b.shape[0]:
            raise ProtocolInputError(f"query {query_id}: {len(ids)} annotation ids for {b.shape[0]} boxes")
        self._queries[query_id] = _Query(height, width, cell_scores(loc, self.cell_px), b, ids)

    def result(self) -> TopXResult:
        """Rank all pooled cells once and score every object at every X and θ."""
        qids = sorted(self._queries)
        if not qids:
            raise ProtocolInputError("no queries to evaluate: nothing was added")
        queries = [self._queries[q] for q in qids]
        n_obj = sum(q.boxes.shape[0] for q in queries)
        if n_obj == 0:
            raise ProtocolInputError(
                f"no annotated objects in the {len(qids)} evaluated queries; top-X accuracy is undefined"
            )
        ranking = rank_cells([q.cells for q in queries], self.fractions, self.seed)
        coverage: dict[int, Tensor] = {}
        iou: dict[int, Tensor] = {}
        box_px: dict[int, Tensor] = {}
        # Queries of one size are scored in batches (one SAT and one gather for many images),
        # chunked so that a batch's integral tables stay small.
        by_size: dict[tuple[int, int], list[int]] = {}
        for i, q in enumerate(queries):
            if q.boxes.shape[0]:
                by_size.setdefault((q.height, q.width), []).append(i)
        kk = torch.tensor(list(ranking.k.values()), dtype=ranking.ranks[0].dtype)[None, :, None, None]
        for (height, width), members in by_size.items():
            cells_per_query = queries[members[0]].cells.numel() * kk.numel()
            step = max(1, _BATCH_ELEMENTS // cells_per_query)
            for start in range(0, len(members), step):
                chunk = members[start : start + step]
                sel = torch.stack([ranking.ranks[i] for i in chunk])[:, None] < kk  # (G, n_X, h, w)
                boxes = torch.cat([queries[i].boxes for i in chunk])
                owner = torch.cat([torch.full((queries[i].boxes.shape[0],), g) for g, i in enumerate(chunk)])
                ranges = box_pixel_ranges(boxes, height, width)
                inter = selected_pixels_in_boxes(sel, ranges, self.cell_px, height, width, owner=owner)
                px = box_areas(ranges)
                counts = [queries[i].boxes.shape[0] for i in chunk]
                parts = (inter.double() / px.double()).T.split(counts)  # (n_i, n_X) per query
                for g, (i, part_px) in enumerate(zip(chunk, px.split(counts), strict=True)):
                    coverage[i], box_px[i] = parts[g], part_px
                    if self.mode == "iou":  # cv2 labelling: one call per image and X
                        value = box_iou(
                            sel[g],
                            queries[i].boxes,
                            self.cell_px,
                            height,
                            width,
                            connectivity=self.connectivity,
                        )
                        iou[i] = value.T
        order = sorted(coverage)
        cov = torch.cat([coverage[i] for i in order])
        iou_t = torch.cat([iou[i] for i in order]) if self.mode == "iou" else None
        value = iou_t if iou_t is not None else cov
        th = torch.tensor(self.thresholds, dtype=torch.float64)
        detected = value[:, :, None] >= th[None, None, :]
        rate = detected.sum(0).double() * (100.0 / n_obj)
        accuracy = {
            x: {t: float(rate[a, b]) for b, t in enumerate(self.thresholds)}
            for a, x in enumerate(self.fractions)
        }
        with_boxes = [(qid, q) for qid, q in zip(qids, queries, strict=True) if q.boxes.shape[0]]
        return TopXResult(
            mode=self.mode,
            cell_px=self.cell_px,
            seed=self.seed,
            connectivity=self.connectivity if self.mode == "iou" else None,
            fractions=tuple(self.fractions),
            thresholds=tuple(self.thresholds),
            n_queries=len(qids),
            total_cells=ranking.total,
            k_cells=dict(ranking.k),
            accuracy=accuracy,
            query_id=torch.cat(
                [torch.full((q.boxes.shape[0],), qid, dtype=torch.int64) for qid, q in with_boxes]
            ),
            object_index=torch.cat([torch.arange(q.boxes.shape[0]) for _, q in with_boxes]),
            annotation_id=[a for _, q in with_boxes for a in q.annotation_ids],
            boxes=torch.cat([q.boxes for _, q in with_boxes]),
            box_px=torch.cat([box_px[i] for i in order]),
            coverage=cov,
            iou=iou_t,
            detected=detected,
        )


def evaluate_topx(
    loc_maps: Mapping[int, Tensor],
    boxes: Mapping[int, Tensor],
    *,
    sizes: Mapping[int, tuple[int, int]] | None = None,
    annotation_ids: Mapping[int, Sequence[int]] | None = None,
    cell_px: int = 10,
    fractions: Sequence[float] = FRACTIONS,
    thresholds: Sequence[float] = THRESHOLDS,
    mode: str = "coverage",
    seed: int = 0,
    connectivity: int = CONNECTIVITY,
) -> TopXResult:
    """Top-X,Y accuracy of LoC maps (query id -> (H, W)) against boxes (query id -> (n, 4) xywh).

    Both mappings must have the same keys (an empty (0, 4) tensor for a query without changes; its
    cells still join the pool). Every map is validated (:func:`~.inputs.as_loc_map`); ``sizes``
    (query id -> native (H, W)) adds the shape check. Maps are read one at a time in id order, so a
    lazy Mapping keeps memory bounded.
    """
    qids = check_query_sets(loc_maps.keys(), boxes.keys())
    acc = TopXAccumulator(
        cell_px=cell_px,
        fractions=fractions,
        thresholds=thresholds,
        mode=mode,
        seed=seed,
        connectivity=connectivity,
    )
    for qid in qids:
        ids = None if annotation_ids is None else annotation_ids.get(qid)
        loc = as_loc_map(qid, loc_maps[qid], lookup_size(sizes, qid))
        acc.add(qid, loc, boxes[qid], annotation_ids=ids)
    return acc.result()


__all__ = [
    "FRACTIONS",
    "MODES",
    "THRESHOLDS",
    "CellRanking",
    "TopXAccumulator",
    "TopXResult",
    "evaluate_topx",
    "num_selected",
    "rank_cells",
    "select_top_cells",
]
