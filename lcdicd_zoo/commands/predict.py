"""``python -m lcdicd_zoo predict method=<m> query=<image or folder> map=<folder or benchmark>``.

Runs one detector on a user's images, no annotations needed. The map is a folder of images (turned
into a format-v1 folder under the run's output, :mod:`lcdicd_zoo.data.image_folder`) or a format-v1
benchmark (its map images are the database, its train images train the generic AE). Models come from
the cache as in ``eval`` (or are trained now, on the benchmark's train images or, for a plain folder,
on the map's images; logged). A query folder is walked with its sub-folders. Per query, under
``<output>/<name>/`` (:func:`output_names`: from its path relative to ``query=``, sanitised, unique):
``overlay.png`` (query | LoC heat map over it with the change boxes | best hypothesis), ``loc.npy``
(float32 (H, W) LoC at the query's size) and ``changes.json`` (change boxes with scores, hypotheses
with scores, timings).
"""

from __future__ import annotations

import hashlib
import json
import logging
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark, ImageRecord, read_rgb, write_image
from lcdicd_zoo.data.image_folder import folder_map, image_files
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.evaluation.inputs import as_loc_map
from lcdicd_zoo.evaluation.metrics.box_ap import detect_changes
from lcdicd_zoo.evaluation.metrics.thresholds import ScoreRange
from lcdicd_zoo.schema import validate
from lcdicd_zoo.training import run_context
from lcdicd_zoo.training.trainer import trainer_kwargs

log = logging.getLogger(__name__)


def method_name(cfg: DictConfig) -> str:
    from hydra.core.hydra_config import HydraConfig

    if HydraConfig.initialized():
        return str(HydraConfig.get().runtime.choices.get("method") or "method")
    return str(cfg.method._target_).rsplit(".", 1)[-1]


MAP_FOLDER, ARTEFACTS, PREDICTIONS = "map_benchmark", "artefacts", "predictions.json"
#: a query's output folder never takes the name of what else a run writes at the top of its folder
RESERVED = (MAP_FOLDER, ARTEFACTS)
MAX_NAME = 100  # characters of a name before it is cut and given a hash of its path


def _safe(text: str) -> str:
    """Letters, digits, ``-`` and ``_`` kept, anything else (``.``, ``/``, spaces, ...) made ``_``."""
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in text)


def output_names(paths: list[Path], root: Path | None = None) -> list[str]:
    """One output folder name per query, distinct and safe: the path relative to ``root`` (the
    ``query=`` folder; a lone file: its name) without its extension, sub-folders joined by ``__``,
    every character but letters, digits, ``-`` and ``_`` made ``_`` (so no name is hidden, ``.``,
    ``..`` or a path). Where two names agree (ignoring case: case-insensitive file systems) or a
    name is one of :data:`RESERVED`, the extension is added (``a_png``, ``a_jpg``); where they still
    agree, ``_2``, ``_3``, ... in path order. E.g. ``[a.png, a.jpg, sub/a.png, ...png]`` ->
    ``[a_png, a_jpg, sub__a, __]``."""
    rels = [p.relative_to(root) if root is not None else Path(p.name) for p in paths]
    base = []
    for rel in rels:
        name = "__".join(_safe(part) for part in (*rel.parent.parts, rel.stem)) or "_"
        if len(name) > MAX_NAME:
            name = f"{name[:MAX_NAME]}_{hashlib.sha256(rel.as_posix().encode()).hexdigest()[:8]}"
        base.append(name)
    folded = Counter(n.casefold() for n in base)
    reserved = {r.casefold() for r in RESERVED}
    wanted = [
        f"{n}_{_safe(rel.suffix.lstrip('.'))}" if folded[n.casefold()] > 1 or n.casefold() in reserved else n
        for n, rel in zip(base, rels, strict=True)
    ]
    taken, names = set(reserved), []
    for name in wanted:
        unique, k = name, 2
        while unique.casefold() in taken:
            unique, k = f"{name}_{k}", k + 1
        taken.add(unique.casefold())
        names.append(unique)
    return names


def heat_rgb(loc: np.ndarray, rng: ScoreRange) -> np.ndarray:
    """LoC -> RGB heat map (inferno) scaled to the run's range [lo, hi], so queries compare."""
    scaled = np.clip((loc - rng.lo) / (rng.hi - rng.lo), 0, 1) if rng.hi > rng.lo else np.zeros_like(loc)
    bgr = cv2.applyColorMap((scaled * 255).astype(np.uint8), cv2.COLORMAP_INFERNO)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def overlay(
    rgb: np.ndarray, loc: np.ndarray, rng: ScoreRange, boxes: np.ndarray, ref: np.ndarray | None
) -> np.ndarray:
    """query | heat map blended over it, with the change boxes (cyan) | best hypothesis (if any)."""
    h = loc.shape[0]
    blend = (0.4 * rgb + 0.6 * heat_rgb(loc, rng)).astype(np.uint8)
    for x, y, bw, bh in boxes.astype(int).tolist():
        cv2.rectangle(blend, (x, y), (x + bw - 1, y + bh - 1), (0, 255, 255), max(1, round(h / 240)))
    panels = [rgb, blend]
    if ref is not None:
        width = round(ref.shape[1] * h / ref.shape[0])
        panels.append(cv2.resize(ref, (width, h), interpolation=cv2.INTER_AREA))
    out = [panels[0]]
    for p in panels[1:]:
        out += [np.full((h, 4, 3), 255, np.uint8), p]
    return np.concatenate(out, axis=1)


def build_detector(cfg: DictConfig) -> ChangeDetector:
    detector = instantiate(cfg.method)
    if not isinstance(detector, ChangeDetector):
        raise ConfigError(f"method._target_ built a {type(detector).__name__}, not a ChangeDetector")
    if detector.reads_ground_truth:
        raise ConfigError(
            f"method={method_name(cfg)} reads the ground truth (a sanity ceiling); predict has none: "
            "use method=lcdicd, ae_baseline or random"
        )
    return detector


@dataclass
class PredictPlan:
    """Everything a run needs before the first prediction."""

    out_dir: Path
    name: str  # the method's name, as ``changes.json`` records it
    detector: ChangeDetector
    context: RunContext
    query: Path  # ``query=``: an image or a folder
    queries: list[Path]  # every query image, in path order
    images: list[np.ndarray]  # their RGB, decoded before any work
    bench: Benchmark  # the map (a format-v1 folder)
    map_ids: torch.Tensor  # every map image id: each query's database
    threshold: float | None  # ``predict.threshold``: the change boxes' cut, when given
    tau: float  # ``predict.tau``: else the cut at this fraction of the run's LoC range


@dataclass
class Answer:
    """One query's prediction and its validated LoC map (float32, the query's size)."""

    pred: Prediction
    loc: torch.Tensor
    seconds: float


@dataclass
class PredictRun:
    """Every query's answer, the run's LoC range and the threshold its change boxes are cut at."""

    answers: list[Answer]  # in the order of ``PredictPlan.queries``
    prepare_s: float
    rng: ScoreRange
    threshold: float
    rule: str  # how the threshold was chosen, in words


def build(cfg: DictConfig) -> PredictPlan:
    """Check the config and build the detector, decode every query, and turn the map into a
    format-v1 folder; no model is prepared yet."""
    validate("predict", cfg)  # every key before any work (the Python API; the CLI checked it already)
    out_dir = Path(cfg.output_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = method_name(cfg)
    detector = build_detector(cfg)
    query = Path(str(cfg.query)).expanduser()
    queries = image_files(query, "query", recursive=True)
    images = [read_rgb(p, context="query image") for p in queries]  # every query decodes before any work
    bench: Benchmark = folder_map(Path(str(cfg.map)).expanduser(), out_dir / MAP_FOLDER)
    map_ids = torch.tensor(sorted(im.id for im in bench.by_role("map")), dtype=torch.long)
    if not map_ids.numel():
        raise ConfigError(f"{bench.root}: the map has no map images")
    if not bench.by_role("train"):
        log.info("predict: %s has no train images; models that need them cannot be trained", bench.root)
    elif bench.root.parent == out_dir:
        log.info("predict: models missing from the cache are trained on the map's %d images", len(map_ids))
    context = run_context(cfg, out_dir / ARTEFACTS / name)
    trainer_kwargs(context.trainer, 1)
    p = cfg.predict
    threshold = float(p.threshold) if p.threshold is not None else None
    return PredictPlan(
        out_dir, name, detector, context, query, queries, images, bench, map_ids, threshold, float(p.tau)
    )


def predict(plan: PredictPlan) -> PredictRun:
    """Prepare the detector, ask it for every query's LoC map (validated here), and fix the
    threshold: ``predict.threshold``, or ``predict.tau`` of the run's LoC range."""
    t0 = time.perf_counter()
    plan.detector.prepare(plan.bench, plan.context)
    prepare_s = time.perf_counter() - t0

    first_id = max(im.id for im in plan.bench.images) + 1  # query ids after every map-folder id
    answers = []
    for i, (path, rgb) in enumerate(zip(plan.queries, plan.images, strict=True)):
        h, w = rgb.shape[:2]
        rec = ImageRecord(first_id + i, str(path), w, h, "query", None, "query")
        t = time.perf_counter()
        pred = plan.detector.predict(Query(rec, to_tensor(rgb), plan.map_ids, None))
        total = time.perf_counter() - t
        loc = as_loc_map(rec.id, pred.loc.detach().cpu(), (h, w)).to(torch.float32)
        answers.append(Answer(pred, loc, total))
    lo = min(float(a.loc.min()) for a in answers)
    hi = max(float(a.loc.max()) for a in answers)
    rng = ScoreRange(lo, hi)
    given = plan.threshold is not None
    threshold = plan.threshold if given else rng.absolute(plan.tau)
    rule = "given" if given else f"lo + {plan.tau:g} (hi - lo) of this run's LoC range"
    return PredictRun(answers, prepare_s, rng, threshold, rule)


def changes_of(loc: torch.Tensor, threshold: float) -> tuple[list[dict[str, Any]], np.ndarray]:
    """The change boxes cut from ``loc`` at ``threshold``, highest score first (stable), and their
    ``[x, y, w, h]`` boxes in component order (what the overlay draws)."""
    det = detect_changes(loc, threshold)
    order = torch.sort(det.scores, descending=True, stable=True).indices
    areas = torch.bincount(det.labels.flatten(), minlength=det.scores.numel() + 1)[1:]
    changes = [
        {"bbox": det.boxes[k].tolist(), "score": float(det.scores[k]), "area_px": int(areas[k])}
        for k in order.tolist()
    ]
    return changes, det.boxes.numpy()


def hypotheses_of(
    pred: Prediction, bench: Benchmark
) -> tuple[list[dict[str, Any]] | None, np.ndarray | None]:
    """A retrieving method's hypotheses (rank, map id, image, score) and its best one's RGB; None
    and None for a method that does not retrieve."""
    if pred.hypothesis_ids is None:
        return None, None
    ids = pred.hypothesis_ids.reshape(-1).tolist()
    scores = pred.hypothesis_scores.reshape(-1).tolist() if pred.hypothesis_scores is not None else None
    hyps = [
        {
            "rank": r + 1,
            "map_id": int(mid),
            "map_image": str(bench.path_of(int(mid))),
            "score": None if scores is None else float(scores[r]),
        }
        for r, mid in enumerate(ids)
    ]
    return hyps, (bench.load_image(int(ids[0])) if ids else None)


def write(plan: PredictPlan, run: PredictRun) -> dict[str, Any]:
    """Per query ``loc.npy``, ``overlay.png`` and ``changes.json`` in its own folder, then
    ``predictions.json``; returns what ``predictions.json`` holds."""
    out_dir, rng, threshold = plan.out_dir, run.rng, run.threshold
    folders = output_names(plan.queries, plan.query if plan.query.is_dir() else None)
    summary = []
    for path, rgb, folder, a in zip(plan.queries, plan.images, folders, run.answers, strict=True):
        qdir = out_dir / folder
        qdir.mkdir(parents=True, exist_ok=True)
        np.save(qdir / "loc.npy", a.loc.numpy())
        changes, boxes = changes_of(a.loc, threshold)
        hyps, ref_rgb = hypotheses_of(a.pred, plan.bench)
        write_image(qdir / "overlay.png", overlay(rgb, a.loc.numpy(), rng, boxes, ref_rgb))
        record = {
            "query": str(path),
            "size": {"width": rgb.shape[1], "height": rgb.shape[0]},
            "method": plan.name,
            "loc": {
                "file": "loc.npy",
                "min": float(a.loc.min()),
                "max": float(a.loc.max()),
                "run_range": [rng.lo, rng.hi],
                "higher": "more likely changed",
            },
            "threshold": {"value": threshold, "rule": run.rule},
            "changes": changes,
            "hypotheses": hyps,
            "timings_ms": {
                "predict": 1000 * a.seconds,
                **{k: 1000 * v for k, v in sorted(a.pred.timings.items())},
                "prepare_once": 1000 * run.prepare_s,
            },
        }
        (qdir / "changes.json").write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
        summary.append({"query": str(path), "folder": str(qdir), "changes": len(changes)})
        best = f"; best hypothesis {hyps[0]['map_image']}" if hyps else ""
        print(f"{path}: {len(changes)} change boxes, {1000 * a.seconds:.1f} ms{best} -> {qdir}")
    result = {
        "method": plan.name,
        "map": str(plan.bench.root),
        "threshold": threshold,
        "threshold_rule": run.rule,
        "prepare_s": run.prepare_s,
        "queries": summary,
    }
    (out_dir / PREDICTIONS).write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    print(f"outputs: {out_dir}")
    return result


def run(cfg: DictConfig) -> dict[str, Any]:
    plan = build(cfg)
    return write(plan, predict(plan))
