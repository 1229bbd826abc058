"""Per-query cost of LCD and of ICD on top of it, for growing maps, on synthetic random features.

Stages, timed per query (medians after :data:`WARMUP` untimed queries; feature extraction excluded):
``lcd``, one distance matrix + NBNN + top-Y; ``ranks``, the hypotheses' part ranks from that same
matrix; ``fusion``, box-space harmonic fusion of the Y hypotheses at the query size + min pooling;
``icd`` = ``ranks`` + ``fusion``. The stages call the library functions the LCD-ICD detector calls
(see ``docs/architecture.md``); ``python -m lcdicd_zoo speed`` prints the table.
"""

from __future__ import annotations

import platform
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import torch
from torch import Tensor

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.fusion.pooling import MinPooling
from lcdicd_zoo.fusion.rank_fusion import HarmonicFusion
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.retrieval.database import FeatureDatabase, LCDSearch, icd_ranks, lcd_search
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

    def __post_init__(self) -> None:
        if self.rank_method not in RANK_METHODS:
            raise ConfigError(f"speed.rank_method={self.rank_method!r}: choose from {RANK_METHODS}")
        if self.distance not in DISTANCE_METHODS:
            raise ConfigError(f"speed.distance={self.distance!r}: choose from {DISTANCE_METHODS}")
        for key in ("dims", "sizes"):
            if not getattr(self, key) or min(getattr(self, key)) < 1:
                raise ConfigError(f"speed.{key}={list(getattr(self, key))}: need one or more values >= 1")
        lows = {"parts": 1, "hypotheses": 1, "width": 1, "height": 1, "repeats": 0, "threads": 0}
        for key, low in lows.items():
            if getattr(self, key) < low:
                raise ConfigError(f"speed.{key}={getattr(self, key)}: must be >= {low}")
        if torch.device(self.device).type == "cuda" and not torch.cuda.is_available():
            raise ConfigError(f"speed.device={self.device}: CUDA is not available here")

    def repeats_for(self, size: int) -> int:
        return self.repeats or (30 if size <= 100 else 10 if size <= 1000 else 5)


@dataclass(frozen=True)
class SpeedRow:
    """Median per-query seconds of each stage for one feature dimension D and map size M."""

    dim: int
    size: int
    queries: int
    lcd: float
    ranks: float
    fusion: float
    icd: float  # median of ranks + fusion per query (not the sum of the two medians)

    @property
    def ratio(self) -> float:
        """(LCD + ICD) / LCD: what ICD adds to the search."""
        return (self.lcd + self.icd) / self.lcd

    @property
    def queries_per_s(self) -> float:
        return 1.0 / (self.lcd + self.icd)


def synthetic_map(settings: SpeedSettings, dim: int, size: int) -> tuple[FeatureDatabase, Tensor]:
    """A map of ``size`` images x ``parts`` random ``dim``-d features, and the queries to time on it."""
    g = torch.Generator(device="cpu").manual_seed(settings.seed)
    device = torch.device(settings.device)
    feats = torch.randn(size, settings.parts, dim, generator=g).to(device)
    queries = torch.randn(WARMUP + settings.repeats_for(size), settings.parts, dim, generator=g).to(device)
    return FeatureDatabase(torch.arange(size, device=device), feats), queries


def query_boxes(settings: SpeedSettings) -> Tensor:
    """The query's ``parts`` boxes: grid5, repeated when ``parts`` differs (only the cost matters)."""
    boxes = Grid5Proposals()(settings.width, settings.height)
    if settings.parts != len(boxes):
        boxes = boxes.repeat((settings.parts + len(boxes) - 1) // len(boxes), 1)[: settings.parts]
    return boxes.to(settings.device)


def lcd_stage(query: Tensor, db: FeatureDatabase, settings: SpeedSettings) -> LCDSearch:
    """The LCD stage, the detector's own call: (n_q, M, n) distances and the top-Y hypotheses."""
    return lcd_search(query, db, settings.hypotheses, distance=settings.distance)


def rank_stage(found: LCDSearch, settings: SpeedSettings) -> Tensor:
    """The first ICD stage, the detector's own call: (Y, n_q) part ranks from LCD's distances."""
    return icd_ranks(found, settings.rank_method)


def loc_stage(boxes: Tensor, ranks: Tensor, worst_rank: int, settings: SpeedSettings) -> Tensor:
    """The second ICD stage: the (H, W) LoC map, fused per hypothesis and min-pooled."""
    loc = HarmonicFusion()(boxes, ranks, settings.height, settings.width, worst_rank=worst_rank)
    return MinPooling()(loc)


def _timed(fn: Callable[[], object], sync: Callable[[], None]) -> tuple[object, float]:
    sync()  # CUDA kernels are asynchronous: without these the clock would stop at launch
    t0 = time.perf_counter()
    out = fn()
    sync()
    return out, time.perf_counter() - t0


def measure_cell(settings: SpeedSettings, dim: int, size: int) -> SpeedRow:
    """Median per-query stage times for one (D, M)."""
    db, queries = synthetic_map(settings, dim, size)
    if settings.distance == "mm":
        _ = db.sq_norms  # cached once per map (a FeatureDatabase property), outside the timed search
    boxes = query_boxes(settings)
    sync = torch.cuda.synchronize if torch.device(settings.device).type == "cuda" else (lambda: None)
    times: dict[str, list[float]] = {s: [] for s in STAGES}
    for i, q in enumerate(queries):
        found, t_lcd = _timed(partial(lcd_stage, q, db, settings), sync)
        ranks, t_rank = _timed(partial(rank_stage, found, settings), sync)
        _, t_fuse = _timed(partial(loc_stage, boxes, ranks, db.num_entries, settings), sync)
        if i >= WARMUP:
            for stage, t in zip(STAGES, (t_lcd, t_rank, t_fuse, t_rank + t_fuse), strict=True):
                times[stage].append(t)
    return SpeedRow(dim, size, len(queries) - WARMUP, **{s: statistics.median(t) for s, t in times.items()})


def measure(settings: SpeedSettings, on_row: Callable[[SpeedRow], None] | None = None) -> list[SpeedRow]:
    """One :class:`SpeedRow` per (D, M), D outer; ``on_row`` sees each as it is done (large maps are slow)."""
    before = torch.get_num_threads()
    if settings.threads:
        torch.set_num_threads(settings.threads)
    try:
        rows = []
        for dim in settings.dims:
            for size in settings.sizes:
                rows.append(measure_cell(settings, dim, size))
                if on_row is not None:
                    on_row(rows[-1])
        return rows
    finally:
        torch.set_num_threads(before)  # a library call should not leave the process's threads changed


def describe(settings: SpeedSettings) -> str:
    """One line: torch, device, threads and the search settings the table was measured with."""
    device = torch.device(settings.device)
    name = torch.cuda.get_device_name(device) if device.type == "cuda" else platform.processor() or "cpu"
    threads = settings.threads or torch.get_num_threads()
    return (
        f"torch {torch.__version__}, device {device} ({name}), {threads} threads; "
        f"n = {settings.parts} parts, Y = {settings.hypotheses}, query {settings.width}x{settings.height}, "
        f"distances {settings.distance!r}, ranks by {settings.rank_method!r}; median per query"
    )


TABLE_HEADER = (
    "| D | M | LCD ms | ICD ms (ranks + fusion/pool) | (LCD+ICD)/LCD | queries/s |\n"
    "| --- | --- | --- | --- | --- | --- |"
)


def format_row(row: SpeedRow) -> str:
    return (
        f"| {row.dim} | {row.size} | {1e3 * row.lcd:.2f} | {1e3 * row.icd:.2f} "
        f"({1e3 * row.ranks:.2f} + {1e3 * row.fusion:.2f}) | {row.ratio:.2f} | {row.queries_per_s:.1f} |"
    )


def format_table(settings: SpeedSettings, rows: list[SpeedRow]) -> str:
    """The description line and a Markdown table, one line per row."""
    return "\n".join([describe(settings), TABLE_HEADER, *map(format_row, rows)])
