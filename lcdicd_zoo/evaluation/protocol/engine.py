"""Runs change detectors on one benchmark under one protocol: same queries, same candidates, same cut.

The engine knows only the :class:`~lcdicd_zoo.detector.ChangeDetector` interface. For each method
it prepares the detector once, asks it for every query's LoC map (and hypotheses), validates each
answer, and feeds the protocol's top-X,Y accuracy (:mod:`.topx`) and the metrics room: LCD metrics
(:mod:`..metrics.lcd_metrics`), pixel AUROC / AP (:mod:`..metrics.pixel_metrics`) and the field's
metrics (:mod:`..metrics.field_metrics`). LoC maps are validated here, once, at this boundary: the
accumulators take them as they are. On an LCD-only benchmark (``info.changes_annotated: false``)
only LCD is scored, so only retrieving methods run.
"""

from __future__ import annotations

import logging
import time
import zlib
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args

import numpy as np
import torch
from tqdm.auto import tqdm

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.detector import SETTINGS, ChangeDetector, Prediction, Query, Setting
from lcdicd_zoo.evaluation.inputs import ProtocolInputError, as_loc_map, benchmark_boxes
from lcdicd_zoo.evaluation.metrics.field_metrics import FieldMetrics, FieldSettings
from lcdicd_zoo.evaluation.metrics.lcd_metrics import RECALL_KS, LCDResult, lcd_metrics
from lcdicd_zoo.evaluation.metrics.passes import score_maps
from lcdicd_zoo.evaluation.metrics.pixel_metrics import PixelMetrics
from lcdicd_zoo.evaluation.protocol.locstore import LocStore
from lcdicd_zoo.evaluation.protocol.sampling import CandidateSampler, QueryPlan
from lcdicd_zoo.evaluation.protocol.sequential import sequential_plan
from lcdicd_zoo.evaluation.protocol.temporal import (
    PairWarper,
    TemporalResult,
    TemporalSettings,
    temporal_consistency,
)
from lcdicd_zoo.evaluation.protocol.topx import FRACTIONS, THRESHOLDS, Mode, TopXAccumulator, TopXResult

log = logging.getLogger(__name__)


@dataclass
class EvalSettings:
    """The protocol's knobs (``eval.*`` in ``conf/eval.yaml``)."""

    setting: Setting = "simultaneous"
    db_size: int | Literal["all"] = 100
    n_hypotheses: int = 10
    cell_px: int = 10
    fractions: Sequence[float] = FRACTIONS
    thresholds: Sequence[float] = THRESHOLDS
    mode: Mode = "coverage"
    recall_at: Sequence[int] = RECALL_KS
    max_queries: int | None = None
    pixel_metrics: bool = True
    loc_memory_mb: float = 1024.0
    seed: int = 0
    field_metrics: FieldSettings = field(default_factory=FieldSettings)
    temporal: TemporalSettings = field(default_factory=TemporalSettings)

    @classmethod
    def from_config(cls, e: Mapping[str, Any], seed: int) -> EvalSettings:
        """From ``eval.*`` as plain values (``cfg.eval`` resolved), with its ``field`` and ``temporal``
        parts, and the run's ``seed``."""
        db_size = e["db_size"] if e["db_size"] == "all" else int(e["db_size"])
        return cls(
            setting=e["setting"],
            db_size=db_size,
            n_hypotheses=int(e["n_hypotheses"]),
            cell_px=int(e["cell_px"]),
            fractions=tuple(float(x) for x in e["fractions"]),
            thresholds=tuple(float(t) for t in e["thresholds"]),
            mode=e["mode"],
            recall_at=tuple(int(k) for k in e["recall_at"]),
            max_queries=e["max_queries"],
            pixel_metrics=bool(e["pixel_metrics"]),
            loc_memory_mb=float(e["loc_memory_mb"]),
            seed=int(seed),
            field_metrics=FieldSettings(**e["field"]) if "field" in e else FieldSettings(),
            temporal=TemporalSettings(**e["temporal"]) if "temporal" in e else TemporalSettings(),
        )

    def __post_init__(self) -> None:
        if self.setting not in SETTINGS:
            raise ProtocolInputError(f"eval.setting must be one of {SETTINGS}, got {self.setting!r}")
        if self.max_queries is not None and self.max_queries < 1:
            raise ProtocolInputError(f"eval.max_queries must be positive or null, got {self.max_queries}")


@dataclass
class MethodResult:
    name: str
    topx: TopXResult | None  # None on an LCD-only benchmark
    lcd: LCDResult | None
    pixels: PixelMetrics | None
    timings: dict[str, float]
    locs: LocStore
    hypotheses: dict[int, list[int]] = field(default_factory=dict)
    field_metrics: FieldMetrics | None = None
    diagnostics: dict[str, Any] = field(
        default_factory=dict
    )  # the detector's own counts (ChangeDetector.diagnostics)
    temporal: TemporalResult | str | None = None  # eval.temporal: the result, or why it was not measured


def latency_percentiles(seconds: Sequence[float]) -> dict[str, float]:
    """Per-query latency p50 / p95 / max in ms (``numpy.percentile``, linear interpolation)."""
    ms = 1000.0 * np.asarray(seconds, dtype=np.float64)
    return {
        "latency_ms/p50": float(np.percentile(ms, 50)),
        "latency_ms/p95": float(np.percentile(ms, 95)),
        "latency_ms/max": float(ms.max()),
    }


def select_queries(bench: Benchmark, max_queries: int | None, seed: int) -> list[int]:
    """All query ids (sorted), or a seeded subset of ``max_queries`` of them (sorted)."""
    ids = sorted(im.id for im in bench.by_role("query"))
    if not ids:
        raise ProtocolInputError(f"{bench.root}: the benchmark has no query images to evaluate")
    if max_queries is not None and max_queries < len(ids):
        rng = np.random.default_rng(zlib.crc32(f"queries/{seed}".encode()))
        ids = sorted(int(i) for i in rng.choice(ids, size=max_queries, replace=False))
    return ids


def sample_query_candidates(
    bench: Benchmark, queries: Sequence[int], settings: EvalSettings
) -> dict[int, torch.Tensor]:
    """Each query's candidate map image ids (``Query.database_ids``) as a long tensor."""
    sampler = CandidateSampler(bench, n=settings.db_size, seed=settings.seed)
    return {q: torch.tensor(sampler(q), dtype=torch.long) for q in queries}


#: ``eval.protocol``'s choices (:func:`plan_queries`)
ProtocolName = Literal["offline", "sequential"]
PROTOCOLS = get_args(ProtocolName)


def plan_queries(bench: Benchmark, settings: EvalSettings, protocol: ProtocolName = "offline") -> QueryPlan:
    """``eval.protocol``'s queries and candidates: the queries of :func:`select_queries`, then offline
    each one's sampled candidates (:func:`sample_query_candidates`), or sequential the replay in time
    order (:func:`~.sequential.sequential_plan`: candidates, the map before each query, the queries
    left out)."""
    queries = select_queries(bench, settings.max_queries, settings.seed)
    if protocol == "sequential":
        return sequential_plan(bench, queries)
    return QueryPlan(queries, sample_query_candidates(bench, queries, settings))


def _check_hypotheses(name: str, qid: int, ids: torch.Tensor | None, candidates: torch.Tensor) -> list[int]:
    if ids is None:
        raise ProtocolInputError(f"method {name!r}, query {qid}: a retrieving method returned no hypotheses")
    hyps = [int(i) for i in ids.reshape(-1).tolist()]
    outside = sorted(set(hyps) - set(candidates.tolist()))
    if outside:
        raise ProtocolInputError(
            f"method {name!r}, query {qid}: hypotheses {outside[:5]} are not in the query's database"
        )
    return hyps


@dataclass
class Answer:
    """One query's prediction with its image-load and latency seconds (what the protocol consumes)."""

    qid: int
    pred: Prediction
    load_s: float
    latency_s: float  # grow_map (sequential) + predict


def predict_query(
    detector: ChangeDetector,
    bench: Benchmark,
    qid: int,
    candidates: Mapping[int, torch.Tensor],
    settings: EvalSettings,
    map_ids: Mapping[int, list[int]] | None = None,
) -> Answer:
    """Load query ``qid``, grow the map (sequential protocol) and ask ``detector``."""
    rec = bench.image(qid)
    t = time.perf_counter()
    image = to_tensor(bench.load_image(rec))
    load_s = time.perf_counter() - t
    gt = bench.reference_of(qid)
    query = Query(rec, image, candidates[qid], gt if settings.setting == "gt_viewpoint" else None)
    t = time.perf_counter()
    if map_ids is not None:
        detector.grow_map(map_ids[qid])
    pred = detector.predict(query)
    return Answer(qid, pred, load_s, time.perf_counter() - t)


#: ``(detector, query ids in order, one query's prediction) -> answers in that order``: in this
#: process (the default) or sharded over processes (``evaluation.protocol.distributed``)
Predictor = Callable[[ChangeDetector, Sequence[int], Callable[[int], Answer]], Iterable[Answer]]


def local_predictor(
    detector: ChangeDetector, queries: Sequence[int], one: Callable[[int], Answer]
) -> Iterable[Answer]:
    return (one(q) for q in queries)


def evaluate_method(
    name: str,
    detector: ChangeDetector,
    bench: Benchmark,
    queries: Sequence[int],
    candidates: Mapping[int, torch.Tensor],
    settings: EvalSettings,
    context: RunContext,
    *,
    progress: bool = True,
    spill_dir: Path | None = None,
    map_ids: Mapping[int, list[int]] | None = None,
    predictor: Predictor | None = None,
    warper: PairWarper | None = None,
) -> MethodResult | None:
    """Prepare ``detector``, predict every query in the order given, and score it.

    ``map_ids`` (the sequential protocol): before query ``q`` the detector's map grows to ``map_ids[q]``.
    ``predictor``: how the queries are predicted (default: one by one here); one that returns None
    (a non-zero rank of a distributed run) makes this return None: only rank 0 scores.
    ``warper``: how swapped maps come back to the query's frame (needed with ``settings.temporal``).
    """
    annotated = bench.changes_annotated
    if not annotated and not (detector.retrieves and settings.setting == "simultaneous"):
        raise ProtocolInputError(
            f"method {name!r}: {bench.root} is an LCD-only benchmark (no change annotations), so only LCD "
            "is scored: run retrieving methods (e.g. methods=[lcdicd]) with eval.setting=simultaneous"
        )
    t0 = time.perf_counter()
    detector.prepare(bench, context)
    prepare_s = time.perf_counter() - t0

    boxes = benchmark_boxes(bench, queries)
    acc = TopXAccumulator(
        settings.cell_px, settings.fractions, settings.thresholds, settings.mode, settings.seed
    )
    locs = LocStore(settings.loc_memory_mb, spill_dir)
    hypotheses: dict[int, list[int]] = {}
    stages: dict[str, float] = defaultdict(float)
    predict_s = load_s = protocol_s = 0.0
    latencies: list[float] = []  # per query: grow_map (sequential) + predict
    answers = (predictor or local_predictor)(
        detector, queries, lambda q: predict_query(detector, bench, q, candidates, settings, map_ids)
    )
    if answers is None:
        return None
    for answer in tqdm(answers, total=len(queries), desc=f"eval {name}", disable=not progress, leave=False):
        qid, pred = answer.qid, answer.pred
        rec = bench.image(qid)
        load_s += answer.load_s
        latencies.append(answer.latency_s)
        predict_s += answer.latency_s
        t = time.perf_counter()
        try:
            loc = as_loc_map(qid, pred.loc.detach().cpu(), (rec.height, rec.width))
        except ProtocolInputError as exc:
            raise ProtocolInputError(f"method {name!r}: {exc}") from None
        if annotated:
            acc.add(qid, loc, boxes[qid], annotation_ids=[a.id for a in bench.annotations_of(qid)])
        locs.put(qid, loc)
        protocol_s += time.perf_counter() - t
        if detector.retrieves:
            hypotheses[qid] = _check_hypotheses(name, qid, pred.hypothesis_ids, candidates[qid])
        for stage, seconds in pred.timings.items():
            stages[stage] += seconds

    diagnostics = dict(detector.diagnostics())  # the forward run's counts, before any swapped pair
    temporal = temporal_of(name, detector, bench, queries, candidates, locs, settings, warper)
    t = time.perf_counter()
    topx = acc.result() if annotated else None
    lcd = None
    if detector.retrieves and settings.setting == "simultaneous":
        lcd = lcd_metrics(hypotheses, {q: bench.reference_of(q) for q in queries}, ks=settings.recall_at)
    pixels = field_metrics = None
    if annotated and (settings.pixel_metrics or settings.field_metrics.enabled):
        pixels, field_metrics = score_maps(
            bench,
            queries,
            locs.items(),  # float32 copies of the maps validated above
            locs.lo,
            locs.hi,
            boxes,
            pixel_metrics=settings.pixel_metrics,
            field=settings.field_metrics,
        )
    protocol_s += time.perf_counter() - t

    n = len(queries)
    timings = {
        "prepare_s": prepare_s,
        "image_load_s": load_s,
        "predict_s": predict_s,
        "predict_ms_per_query": 1000.0 * predict_s / n,
        "protocol_s": protocol_s,
        **{f"stage_ms_per_query/{k}": 1000.0 * v / n for k, v in sorted(stages.items())},
        **latency_percentiles(latencies),
        # what training each model it used cost when that model was trained (cached or not)
        **{f"training_s/{k}": v for k, v in sorted(context.trained.items()) if v is not None},
    }
    log.info(
        "%s: prepare %.2f s, predict %.1f ms/query, protocol %.2f s",
        name,
        prepare_s,
        timings["predict_ms_per_query"],
        protocol_s,
    )
    return MethodResult(
        name, topx, lcd, pixels, timings, locs, hypotheses, field_metrics, diagnostics, temporal
    )


def temporal_of(
    name: str,
    detector: ChangeDetector,
    bench: Benchmark,
    queries: Sequence[int],
    candidates: Mapping[int, torch.Tensor],
    locs: LocStore,
    settings: EvalSettings,
    warper: PairWarper | None,
) -> TemporalResult | str | None:
    """``eval.temporal``: the method's temporal consistency, or the reason it is not measured; None
    when not asked for."""
    if not settings.temporal.enabled:
        return None
    if settings.setting != "gt_viewpoint":
        return "measured in the gt_viewpoint setting only (the pair is the protocol's: query, GT reference)"
    if not bench.changes_annotated:
        return "the benchmark has no change annotations"
    if not detector.swaps:
        kind = type(detector).__name__
        return f"{kind} does not compare a query with one given reference (ChangeDetector.swaps)"
    if warper is None:
        raise ValueError("eval.temporal needs a PairWarper")
    result = temporal_consistency(name, detector, bench, queries, candidates, locs, settings.temporal, warper)
    log.info(
        "%s: temporal consistency over %d pairs: IoU %.3f, AUROC %s forward / %s swapped",
        name,
        result.pairs,
        result.iou,
        result.auroc_forward,
        result.auroc_swapped,
    )
    return result
