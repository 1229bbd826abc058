"""Per-query cost of LCD and of ICD on top of it, for growing maps and each map index, on synthetic
features (i.i.d. Gaussian, or ``views`` noisy views per place so that the top-10 means something).

Stages, timed per query (medians after :data:`WARMUP` untimed queries; feature extraction excluded):
``lcd``, one distance matrix + NBNN + top-Y; ``ranks``, the hypotheses' part ranks from that same
matrix; ``fusion``, box-space harmonic fusion of the Y hypotheses + min pooling on the query's box grid,
then one gather to the query size;
``icd`` = ``ranks`` + ``fusion``. The stages call what the LCD-ICD detector calls, the map index's
``lcd`` and ``ranks`` (docs/architecture.md §6.13); per index also its build time, its memory (the
index's own arrays plus the stored features it rescores with, an estimate: see ``index_bytes``) and,
for an approximate one, the NBNN top-Y recall against ``exact`` (the share of exact's Y hypotheses it
returns, averaged over the timed queries). ``python -m lcdicd_zoo speed`` prints the table.
"""

from __future__ import annotations

import platform
import statistics
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import partial

import torch
from torch import Tensor

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.fusion.pooling import MinPooling, fuse_and_pool
from lcdicd_zoo.fusion.rank_fusion import HarmonicFusion
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.retrieval.index import DenseIndex, ExactIndex, FaissIndex, Found, MapIndex, NBNNWeights
from lcdicd_zoo.retrieval.nbnn import DISTANCE_METHODS
from lcdicd_zoo.retrieval.ranks import RANK_METHODS

STAGES = ("lcd", "ranks", "fusion", "icd")
WARMUP = 2  # untimed first queries: allocator and kernel set-up would dominate tiny maps


@dataclass(frozen=True)
class SpeedSettings:
    """What to time: every (D, M) of ``dims`` x ``sizes``, and how each query is searched."""

    dims: tuple[int, ...] = (1024, 4096)
    sizes: tuple[int, ...] = (100, 1000, 10000)
    parts: int = 6
    hypotheses: int = 10
    width: int = 320
    height: int = 240
    repeats: int = 0  # timed queries per cell; 0 picks 30 / 10 / 5 by M
    rank_method: str = "count"
    distance: str = "exact"
    device: str = "cpu"
    threads: int = 0  # 0 keeps torch's default
    seed: int = 0
    views: int = 1  # map images per place (1: i.i.d. features); queries are new views of a place
    noise: float = 0.5  # std of a view's offset from its place (place centres have std 1)

    def __post_init__(self) -> None:
        if self.rank_method not in RANK_METHODS:
            raise ConfigError(f"speed.rank_method={self.rank_method!r}: choose from {RANK_METHODS}")
        if self.distance not in DISTANCE_METHODS:
            raise ConfigError(f"speed.distance={self.distance!r}: choose from {DISTANCE_METHODS}")
        for key in ("dims", "sizes"):
            if not getattr(self, key) or min(getattr(self, key)) < 1:
                raise ConfigError(f"speed.{key}={list(getattr(self, key))}: need one or more values >= 1")
        lows = {"parts": 1, "hypotheses": 1, "width": 1, "height": 1, "repeats": 0, "threads": 0, "views": 1}
        for key, low in lows.items():
            if getattr(self, key) < low:
                raise ConfigError(f"speed.{key}={getattr(self, key)}: must be >= {low}")
        if torch.device(self.device).type == "cuda" and not torch.cuda.is_available():
            raise ConfigError(f"speed.device={self.device}: CUDA is not available here")

    def repeats_for(self, size: int) -> int:
        return self.repeats or (30 if size <= 100 else 10 if size <= 1000 else 5)


@dataclass(frozen=True)
class SpeedRow:
    """Median per-query seconds of each stage for one index, feature dimension D and map size M."""

    dim: int
    size: int
    queries: int
    lcd: float
    ranks: float
    fusion: float
    icd: float  # median of ranks + fusion per query (not the sum of the two medians)
    index: str = "dense"
    entries: int = 0  # part features in the map (M x n)
    build_s: float = 0.0
    memory_mb: float = 0.0
    recall: float | None = None  # NBNN top-Y recall against exact (None: an exact index)

    @property
    def ratio(self) -> float:
        """(LCD + ICD) / LCD: what ICD adds to the search."""
        return (self.lcd + self.icd) / self.lcd

    @property
    def queries_per_s(self) -> float:
        return 1.0 / (self.lcd + self.icd)


def synthetic_map(settings: SpeedSettings, dim: int, size: int) -> tuple[FeatureDatabase, Tensor]:
    """A map of ``size`` images x ``parts`` ``dim``-d features, and the queries to time on it.

    ``views == 1``: i.i.d. N(0, 1) features and queries. ``views > 1``: image ``m`` is a view of place
    ``m // views``: the place's centre (N(0, 1) per part) plus ``noise`` x N(0, 1); a query is one
    more view of a random place.
    """
    g = torch.Generator(device="cpu").manual_seed(settings.seed)
    device = torch.device(settings.device)
    n_q = WARMUP + settings.repeats_for(size)
    if settings.views == 1:
        feats = torch.randn(size, settings.parts, dim, generator=g)
        queries = torch.randn(n_q, settings.parts, dim, generator=g)
    else:
        places = (size + settings.views - 1) // settings.views
        centres = torch.randn(places, settings.parts, dim, generator=g)
        feats = torch.empty(size, settings.parts, dim)
        for s in range(0, size, 65536):  # chunked: a 1M-entry map is generated without a second copy
            rows = torch.arange(s, min(size, s + 65536))
            noise = torch.randn(rows.numel(), settings.parts, dim, generator=g)
            feats[rows] = centres[rows // settings.views] + settings.noise * noise
        which = torch.randint(places, (n_q,), generator=g)
        queries = centres[which] + settings.noise * torch.randn(n_q, settings.parts, dim, generator=g)
    return FeatureDatabase(torch.arange(size, device=device), feats.to(device)), queries.to(device)


def query_boxes(settings: SpeedSettings) -> Tensor:
    """The query's ``parts`` boxes: grid5, repeated when ``parts`` differs (only the cost matters)."""
    boxes = Grid5Proposals()(settings.width, settings.height)
    if settings.parts != len(boxes):
        boxes = boxes.repeat((settings.parts + len(boxes) - 1) // len(boxes), 1)[: settings.parts]
    return boxes.to(settings.device)


def lcd_stage(query: Tensor, index: MapIndex, settings: SpeedSettings) -> Found:
    """The LCD stage, the detector's own call: the index's top-Y hypotheses (and its search state)."""
    return index.lcd(query, settings.hypotheses, NBNNWeights())


def rank_stage(found: Found, index: MapIndex, settings: SpeedSettings) -> Tensor:
    """The first ICD stage, the detector's own call: (Y, n_q) part ranks from LCD's search."""
    return index.ranks(found)


def loc_stage(boxes: Tensor, found: Found, ranks: Tensor, settings: SpeedSettings) -> Tensor:
    """The second ICD stage, the detector's own call: the (H, W) LoC map, harmonic-fused and min-pooled
    on the query's box grid, then gathered to pixels."""
    return fuse_and_pool(
        HarmonicFusion(),
        MinPooling(),
        boxes,
        ranks,
        settings.height,
        settings.width,
        worst_rank=found.num_entries,
        scores=found.hypothesis_scores,
    )


def _timed(fn: Callable[[], object], sync: Callable[[], None]) -> tuple[object, float]:
    sync()  # CUDA kernels are asynchronous: without these the clock would stop at launch
    t0 = time.perf_counter()
    out = fn()
    sync()
    return out, time.perf_counter() - t0


def default_indexes(settings: SpeedSettings) -> dict[str, Callable[[], MapIndex]]:
    """``dense`` with the settings' distance and rank method: what ``speed`` timed before indexes."""
    return {"dense": lambda: DenseIndex(settings.distance, settings.rank_method)}


def index_bytes(index: MapIndex) -> int:
    """Memory of ``index``: its stored features (+ ids, + exact's norms) and a faiss index's own arrays
    (flat / IVF: 4 D bytes per entry (+ 8 for IVF ids); IVF-PQ: code + id bytes; HNSW: vectors + 2 x
    hnsw_m 4-byte level-0 links per entry; coarse centroids added; upper HNSW levels left out)."""
    db = index.database
    total = db.feats.element_size() * db.feats.numel() + 8 * db.num_images
    if isinstance(index, ExactIndex):
        total += 4 * db.num_images * db.num_parts
    if isinstance(index, FaissIndex):
        n, d = db.num_images * db.num_parts, db.feats.shape[2]
        per = {
            "flat": 4 * d,
            "ivf": 4 * d + 8,
            "ivfpq": index.pq_m * index.pq_bits // 8 + 8,
            "hnsw": 4 * d + 8 * index.hnsw_m,
        }[index.kind]
        total += n * per + (4 * d * index.nlist if index.kind in ("ivf", "ivfpq") else 0)
    return total


def exact_tops(db: FeatureDatabase, queries: Tensor, settings: SpeedSettings) -> list[set[int]]:
    """Each query's exact top-Y hypotheses (``index=exact``), untimed."""
    ref = ExactIndex()
    ref.build(db)
    return [set(ref.lcd(q, settings.hypotheses, NBNNWeights()).hypothesis_ids.tolist()) for q in queries]


def measure_cell(
    settings: SpeedSettings,
    dim: int,
    size: int,
    indexes: Mapping[str, Callable[[], MapIndex]] | None = None,
) -> list[SpeedRow]:
    """One row per index: median per-query stage times for one (D, M), build time, memory, recall."""
    db, queries = synthetic_map(settings, dim, size)
    boxes = query_boxes(settings)
    sync = torch.cuda.synchronize if torch.device(settings.device).type == "cuda" else (lambda: None)
    reference: list[set[int]] | None = None
    rows = []
    for name, make in (indexes or default_indexes(settings)).items():
        index = make()
        t0 = time.perf_counter()
        index.build(db)
        if isinstance(index, FaissIndex):
            index.ensure_trained()  # IVF trains on the map: part of its build time
        if settings.distance == "mm":
            _ = db.sq_norms  # cached once per map (a FeatureDatabase property), outside the timed search
        build_s = time.perf_counter() - t0
        times: dict[str, list[float]] = {s: [] for s in STAGES}
        tops: list[set[int]] = []
        for i, q in enumerate(queries):
            found, t_lcd = _timed(partial(lcd_stage, q, index, settings), sync)
            ranks, t_rank = _timed(partial(rank_stage, found, index, settings), sync)
            _, t_fuse = _timed(partial(loc_stage, boxes, found, ranks, settings), sync)
            tops.append(set(found.hypothesis_ids.tolist()))
            if i >= WARMUP:
                for stage, t in zip(STAGES, (t_lcd, t_rank, t_fuse, t_rank + t_fuse), strict=True):
                    times[stage].append(t)
        exact = isinstance(index, ExactIndex) or (isinstance(index, DenseIndex) and index.distance == "exact")
        if reference is None:  # the exact hypotheses that recall is measured against
            reference = tops if exact else exact_tops(db, queries, settings)
        recall = None
        if not exact:
            hits = [len(a & b) / len(b) for a, b in zip(tops[WARMUP:], reference[WARMUP:], strict=True)]
            recall = statistics.fmean(hits)
        medians = {s: statistics.median(t) for s, t in times.items()}
        rows.append(
            SpeedRow(
                dim, size, len(queries) - WARMUP, **medians, index=name, entries=db.num_entries,
                build_s=build_s, memory_mb=index_bytes(index) / 2**20, recall=recall,
            )
        )  # fmt: skip
        del index
    return rows


def measure(
    settings: SpeedSettings,
    on_row: Callable[[SpeedRow], None] | None = None,
    indexes: Mapping[str, Callable[[], MapIndex]] | None = None,
) -> list[SpeedRow]:
    """Rows per (D, M) and index, D outer; ``on_row`` sees each as it is done (large maps are slow).

    ``indexes``: name -> a factory of a fresh :class:`MapIndex` (default: ``dense`` alone).
    """
    before = torch.get_num_threads()
    if settings.threads:
        torch.set_num_threads(settings.threads)
    try:
        rows = []
        for dim in settings.dims:
            for size in settings.sizes:
                for row in measure_cell(settings, dim, size, indexes):
                    rows.append(row)
                    if on_row is not None:
                        on_row(row)
        return rows
    finally:
        torch.set_num_threads(before)  # a library call should not leave the process's threads changed


def describe(settings: SpeedSettings) -> str:
    """One line: torch, device, threads and the search settings the table was measured with."""
    device = torch.device(settings.device)
    name = torch.cuda.get_device_name(device) if device.type == "cuda" else platform.processor() or "cpu"
    threads = settings.threads or torch.get_num_threads()
    data = (
        "i.i.d. features" if settings.views == 1 else f"{settings.views} views/place, noise {settings.noise}"
    )
    return (
        f"torch {torch.__version__}, device {device} ({name}), {threads} threads; "
        f"n = {settings.parts} parts, Y = {settings.hypotheses}, query {settings.width}x{settings.height}, "
        f"dense: distances {settings.distance!r}, ranks by {settings.rank_method!r}; "
        f"{data}; "
        "median per query"
    )


TABLE_HEADER = (
    "| index | D | M | entries | build s | memory MB | LCD ms | ICD ms (ranks + fusion/pool) "
    "| (LCD+ICD)/LCD | queries/s | top-Y recall |\n"
    "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
)


def format_row(row: SpeedRow) -> str:
    recall = "exact" if row.recall is None else f"{100 * row.recall:.1f}%"
    return (
        f"| {row.index} | {row.dim} | {row.size} | {row.entries} | {row.build_s:.2f} | {row.memory_mb:.0f} "
        f"| {1e3 * row.lcd:.2f} | {1e3 * row.icd:.2f} ({1e3 * row.ranks:.2f} + {1e3 * row.fusion:.2f}) "
        f"| {row.ratio:.2f} | {row.queries_per_s:.1f} | {recall} |"
    )


def format_table(settings: SpeedSettings, rows: list[SpeedRow]) -> str:
    """The description line and a Markdown table, one line per row."""
    return "\n".join([describe(settings), TABLE_HEADER, *map(format_row, rows)])
