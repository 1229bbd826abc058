"""``python -m lcdicd_zoo eval``: run the configured methods head to head and write every report.

Three stages: :func:`build` (check the config, build the methods, load the benchmark, pick the
queries and their candidates), :func:`evaluate` (every method through the engine) and :func:`write`
(every output file, each from the module that owns it).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
from hydra.errors import InstantiationException
from hydra.utils import get_class, instantiate
from omegaconf import DictConfig, OmegaConf, open_dict

from lcdicd_zoo.commands.preflight import one_line
from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark, load_benchmark
from lcdicd_zoo.data.source import LoadReport, load_from_config
from lcdicd_zoo.detector import ChangeDetector
from lcdicd_zoo.errors import ConfigError, UserError
from lcdicd_zoo.evaluation.protocol.engine import (
    PROTOCOLS,
    EvalSettings,
    MethodResult,
    Predictor,
    evaluate_method,
    plan_queries,
)
from lcdicd_zoo.evaluation.reports.outputs import write_run
from lcdicd_zoo.registration.pair_warps import GTPairWarps
from lcdicd_zoo.schema import validate
from lcdicd_zoo.schema.commands import unknown_method
from lcdicd_zoo.schema.components import model_keys
from lcdicd_zoo.training import run_context
from lcdicd_zoo.training.trainer import trainer_kwargs

log = logging.getLogger(__name__)


@dataclass
class EvalPlan:
    """Everything a run needs before the first prediction."""

    out_dir: Path
    settings: EvalSettings
    detectors: dict[str, ChangeDetector]  # in table order
    contexts: dict[str, RunContext]
    bench: Benchmark
    load_report: LoadReport
    queries: list[int]
    candidates: dict[int, torch.Tensor]  # query id -> the map ids it may retrieve from
    progress: bool
    t_start: float  # perf_counter before loading the benchmark
    t_eval: float  # perf_counter after it: card run times exclude generating the benchmark
    map_ids: dict[int, list[int]] | None = None  # sequential protocol: the map before each query
    train_data: dict[str, Any] | None = None  # cross-domain: the learned parts' benchmark (cross_domain)


def settings_from(cfg: DictConfig) -> EvalSettings:
    """``eval.*`` (resolved) and the run's seed as the protocol's typed settings."""
    return EvalSettings.from_config(to_plain(cfg.eval), seed=int(cfg.seed))


def check_protocol(cfg: DictConfig) -> None:
    if cfg.eval.protocol not in PROTOCOLS:
        raise ConfigError(f"eval.protocol={cfg.eval.protocol!r}: choose from {PROTOCOLS}")
    if cfg.eval.protocol == "sequential" and cfg.eval.db_size != "all":
        raise ConfigError(
            "eval.protocol=sequential searches every earlier session's map image: set eval.db_size=all"
        )


def method_names(cfg: DictConfig) -> list[str]:
    """``methods=[...]``: non-empty, no name twice."""
    names = list(cfg.methods)
    if not names:
        raise ConfigError("methods=[] is empty; name at least one method, e.g. methods=[random,oracle]")
    if len(set(names)) != len(names):
        raise ConfigError(f"methods lists a method twice: {names}")
    return names


def build_method(cfg: DictConfig, name: str) -> ChangeDetector:
    configured = sorted(cfg.get("method") or {})
    if name not in configured:
        raise unknown_method(name, configured)
    try:
        detector = instantiate(cfg.method[name])
    except InstantiationException as exc:
        if isinstance(exc.__cause__, UserError):  # a constructor's own message, without Hydra's wrapping
            raise exc.__cause__ from None
        raise ConfigError(f"method.{name}: cannot be built: {one_line(exc)}") from None
    if not isinstance(detector, ChangeDetector):
        raise ConfigError(f"method.{name}._target_ built a {type(detector).__name__}, not a ChangeDetector")
    return detector


def prepare_context(cfg: DictConfig, settings: EvalSettings, out_dir: Path, name: str) -> RunContext:
    """What method ``name``'s ``prepare`` gets: seed, device, its artefact folder, how to train what is
    missing (whether, with which Trainer) and the model / feature cache root."""
    context = run_context(cfg, out_dir / "artefacts" / name)
    # a bad trainer key fails before any work, not after a method has trained
    trainer_kwargs(context.trainer, 1)
    return context


def learned_parts(cfg: DictConfig) -> list[str]:
    """The trainable models composed into the config (:func:`~lcdicd_zoo.schema.components.model_keys`,
    the ``model@<name>`` lines of conf/eval.yaml), in config order, but a model that learns the
    evaluated map itself (``learns_the_map``, the AE baseline): not a part another benchmark can train."""
    node = {k: v for k, v in cfg.items_ex(resolve=False)}  # unresolved: output_dir needs a Hydra run
    return [
        k for k in model_keys(node) if not getattr(get_class(str(node[k]._target_)), "learns_the_map", False)
    ]


def _uses(node: Any, model: Mapping[str, Any]) -> list[dict]:
    """The dicts inside a resolved method config that are ``model`` (same name and ``_target_``)."""
    if isinstance(node, dict):
        own = (
            [node] if node.get("name") == model["name"] and node.get("_target_") == model["_target_"] else []
        )
        return own + [d for v in node.values() for d in _uses(v, model)]
    if isinstance(node, list):
        return [d for v in node for d in _uses(v, model)]
    return []


def cross_domain(cfg: DictConfig, settings: EvalSettings, out_dir: Path) -> dict[str, Any] | None:
    """``train_data=<benchmark>``: every learned part the run's methods use is found in the cache for
    that benchmark, or trained on it now (``eval.train_missing``), and given to the methods as their
    ``checkpoint``; a part given its own ``checkpoint`` keeps it. Returns what ``metrics.json`` records
    (``train_data``: the benchmark and each part's folder), None when in-domain."""
    value = cfg.get("train_data")
    if not value:
        return None
    from lcdicd_zoo.store.keys import cache_root
    from lcdicd_zoo.training import find_or_fit
    from lcdicd_zoo.training.cached_fit import named_benchmark_folder

    folder = named_benchmark_folder(
        str(value), "train_data", cache_root(cfg.cache_dir), what="benchmark folder"
    )
    source = load_benchmark(folder, check_images=False)
    methods = {n: OmegaConf.to_container(cfg.method[n], resolve=True) for n in method_names(cfg)}
    parts: dict[str, str] = {}
    for name in learned_parts(cfg):
        model = OmegaConf.to_container(cfg[name], resolve=True) if name in cfg else None
        uses = [d for node in methods.values() for d in _uses(node, model)] if model else []
        if not uses:
            continue
        given = model.get("checkpoint")
        if not given:
            trainable = instantiate(cfg[name])
            if hasattr(trainable, "check_data"):
                trainable.check_data(source)
            given = str(find_or_fit(trainable, source, prepare_context(cfg, settings, out_dir, name)))
            log.info("%s: cross-domain (train_data): the one of %s: %s", name, folder, given)
        for d in uses:
            d["checkpoint"] = given
        parts[name] = str(given)
    with open_dict(cfg):
        for n, node in methods.items():
            cfg.method[n] = node
    return {"benchmark": str(folder), "name": source.info.get("name"), "models": parts}


def check_lcd_only(bench: Benchmark, detectors: dict[str, ChangeDetector], settings: EvalSettings) -> None:
    """An LCD-only benchmark scores LCD alone: every method must retrieve, in the simultaneous setting."""
    others = [n for n, d in detectors.items() if not d.retrieves]
    if others or settings.setting != "simultaneous":
        raise ConfigError(
            f"{bench.root} is an LCD-only benchmark (info.changes_annotated is false): only LCD is "
            f"scored, so every method must retrieve and eval.setting must be simultaneous; methods that "
            f"do not retrieve: {others} (e.g. methods=[lcdicd])"
        )


def set_threads(threads: int) -> None:
    """``eval.threads``: torch's intra-op threads and OpenCV's for this process (0 leaves both)."""
    if threads > 0:
        import cv2

        torch.set_num_threads(threads)
        cv2.setNumThreads(threads)


def build(cfg: DictConfig) -> EvalPlan:
    """Check the config and build the methods (before any slow work), then load the benchmark and
    pick the queries and their candidates."""
    validate("eval", cfg)  # every key's type and range, devices, paths, methods: before any work
    check_protocol(cfg)
    set_threads(int(cfg.eval.get("threads", 0)))
    out_dir = Path(cfg.output_dir)
    settings = settings_from(cfg)
    cross = cross_domain(cfg, settings, out_dir)
    detectors = {n: build_method(cfg, n) for n in method_names(cfg)}
    contexts = {n: prepare_context(cfg, settings, out_dir, n) for n in detectors}
    out_dir.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    bench, report = load_from_config(
        cfg.data, progress=bool(cfg.eval.progress), on_mismatch=str(cfg.cache_on_mismatch)
    )
    t_eval = time.perf_counter()
    if not bench.changes_annotated:
        check_lcd_only(bench, detectors, settings)
    query_plan = plan_queries(bench, settings, cfg.eval.protocol)
    queries, candidates, map_ids = query_plan.queries, query_plan.candidates, query_plan.map_ids
    if cfg.eval.protocol == "sequential":
        log.info(
            "eval: sequential protocol, %d queries without an earlier GT session left out",
            len(query_plan.skipped),
        )
    log.info(
        "eval: %d queries, %d objects, database N=%s, setting %s",
        len(queries),
        sum(len(bench.annotations_of(q)) for q in queries),
        settings.db_size,
        settings.setting,
    )
    return EvalPlan(
        out_dir=out_dir,
        settings=settings,
        detectors=detectors,
        contexts=contexts,
        bench=bench,
        load_report=report,
        queries=queries,
        candidates=candidates,
        progress=bool(cfg.eval.progress),
        t_start=t_start,
        t_eval=t_eval,
        map_ids=map_ids,
        train_data=cross,
    )


def evaluate(
    plan: EvalPlan, predictor: Predictor | None = None, refused: dict[str, str] | None = None
) -> list[MethodResult] | None:
    """Every method through the engine, in table order, on the same queries and candidates; None on
    a non-zero rank of a distributed run.

    ``refused`` (the leaderboard's): a method that cannot run on this benchmark does not stop the
    others; its one-line reason is put there instead (a :class:`UserError`: ``cannot run: ...``; any
    other exception: ``failed: <type>: ...``, its traceback logged). Without it, the first error stops
    the run, as ``eval`` does."""
    # eval.temporal: each GT pair registered once, shared by every method (swapped maps come back to
    # the query's frame through it)
    warper = GTPairWarps(plan.bench) if plan.settings.temporal.enabled else None
    results = []
    for name, detector in plan.detectors.items():
        try:
            results.append(
                evaluate_method(
                    name,
                    detector,
                    plan.bench,
                    plan.queries,
                    plan.candidates,
                    plan.settings,
                    plan.contexts[name],
                    progress=plan.progress,
                    spill_dir=plan.out_dir / ".loc_spill",
                    map_ids=plan.map_ids,
                    predictor=predictor,
                    warper=warper,
                )
            )
        except UserError as exc:
            if refused is None:
                raise
            refused[name] = f"cannot run: {one_line(exc)}"
            log.warning("%s: %s", name, refused[name])
        except Exception as exc:  # noqa: BLE001 - one method's failure is that method's row
            if refused is None:
                raise
            refused[name] = f"failed: {type(exc).__name__}: {one_line(exc)}"
            log.exception("%s: %s", name, refused[name])
    if refused is not None and not results:
        reasons = "; ".join(f"{n}: {r}" for n, r in refused.items())
        raise UserError(f"no method ran on {plan.bench.root}: {reasons}")
    return None if any(r is None for r in results) else results


def _group_choices() -> dict[str, str]:
    """The config-group options of this run (e.g. feature: thumbnail), when run under Hydra."""
    from hydra.core.hydra_config import HydraConfig

    if not HydraConfig.initialized():
        return {}
    return {
        str(k): str(v) for k, v in HydraConfig.get().runtime.choices.items() if not str(k).startswith("hydra")
    }


def write(
    cfg: DictConfig, plan: EvalPlan, results: list[MethodResult], refused: dict[str, str] | None = None
) -> dict[str, Any]:
    """Tables, per-object CSV, figures, LoC maps (``eval.save_loc``) and ``metrics.json``, each written by
    the report module that owns it (:func:`~lcdicd_zoo.evaluation.reports.outputs.write_run`); returns
    the metrics. Releases the results' LoC maps. ``refused``: the methods that did not run and why
    (:func:`evaluate`), kept in ``metrics.json`` under ``refused`` and printed."""
    return write_run(
        plan.out_dir,
        bench=plan.bench,
        load_report=plan.load_report,
        queries=plan.queries,
        settings=plan.settings,
        results=results,
        n_overlays=int(cfg.eval.n_overlays),
        save_loc=bool(cfg.eval.save_loc),
        t_start=plan.t_start,
        t_eval=plan.t_eval,
        config=OmegaConf.to_container(cfg, resolve=True),
        choices=_group_choices(),
        refused=refused,
        train_data=plan.train_data,
    )


def predictor_of(cfg: DictConfig) -> Predictor | None:
    """``trainer.devices > 1``: prediction through Lightning, sharded over processes; else in this one."""
    devices = cfg.trainer.get("devices", 1)
    if devices in (1, "1", None):
        return None
    from lcdicd_zoo.evaluation.protocol.distributed import lightning_predictor

    return lightning_predictor(to_plain(cfg.trainer))


def run(cfg: DictConfig) -> dict[str, Any] | None:
    plan = build(cfg)
    results = evaluate(plan, predictor_of(cfg))
    if results is None:  # a non-zero rank: rank 0 writes the reports
        return None
    return write(cfg, plan, results)
