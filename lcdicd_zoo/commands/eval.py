"""``python -m lcdicd_zoo eval``: run the configured methods head to head and write every report."""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.detector import ChangeDetector
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.evaluation.engine import (
    EvalSettings,
    MethodResult,
    evaluate_method,
    sample_query_databases,
    select_queries,
)
from lcdicd_zoo.evaluation.figures import plot_accuracy, plot_lcd_recall, write_overlays
from lcdicd_zoo.evaluation.reports import (
    environment,
    lcd_table,
    per_object_rows,
    pixel_table,
    table_b,
    timing_table,
)
from lcdicd_zoo.tables import Table

log = logging.getLogger(__name__)


def settings_from(cfg: DictConfig) -> EvalSettings:
    e = cfg.eval
    db_size = e.db_size if e.db_size == "all" else int(e.db_size)
    return EvalSettings(
        setting=e.setting,
        db_size=db_size,
        n_hypotheses=int(e.n_hypotheses),
        cell_px=int(e.cell_px),
        fractions=tuple(float(x) for x in e.fractions),
        thresholds=tuple(float(t) for t in e.thresholds),
        mode=e.mode,
        recall_at=tuple(int(k) for k in e.recall_at),
        max_queries=e.max_queries,
        pixel_metrics=bool(e.pixel_metrics),
        loc_memory_mb=float(e.loc_memory_mb),
        seed=int(cfg.seed),
    )


def build_method(cfg: DictConfig, name: str) -> ChangeDetector:
    configured = sorted(cfg.get("method") or {})
    if name not in configured:
        raise ConfigError(
            f"unknown method {name!r} in methods=[...]; configured: {configured}. A method of your own needs "
            f"its config under method.{name} (e.g. +method@method.{name}={name})"
        )
    detector = instantiate(cfg.method[name])
    if not isinstance(detector, ChangeDetector):
        raise ConfigError(f"method.{name}._target_ built a {type(detector).__name__}, not a ChangeDetector")
    return detector


def _write_table(table: Table, out_dir: Path, stem: str) -> None:
    (out_dir / f"{stem}.md").write_text(table.to_markdown() + "\n", encoding="utf-8")
    (out_dir / f"{stem}.csv").write_text(table.to_csv(), encoding="utf-8")


def _write_csv(rows: list[dict[str, Any]], path: Path) -> None:
    import csv

    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["method"])
        writer.writeheader()
        writer.writerows(rows)


def _group_choices() -> dict[str, str]:
    """The config-group options of this run (e.g. feature: thumbnail), when run under Hydra."""
    from hydra.core.hydra_config import HydraConfig

    if not HydraConfig.initialized():
        return {}
    return {
        str(k): str(v) for k, v in HydraConfig.get().runtime.choices.items() if not str(k).startswith("hydra")
    }


def run(cfg: DictConfig) -> dict:
    out_dir = Path(cfg.output_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    names = list(cfg.methods)
    if not names:
        raise ConfigError("methods=[] is empty; name at least one method, e.g. methods=[random,oracle]")
    if len(set(names)) != len(names):
        raise ConfigError(f"methods lists a method twice: {names}")
    detectors = {n: build_method(cfg, n) for n in names}  # fail on a bad method before any work
    settings = settings_from(cfg)
    t_start = time.perf_counter()
    bench, report = load_from_config(cfg.data, progress=bool(cfg.eval.progress))
    t_eval = time.perf_counter()  # card run times exclude generating the benchmark
    queries = select_queries(bench, settings.max_queries, settings.seed)
    databases = sample_query_databases(bench, queries, settings)
    log.info(
        "eval: %d queries, %d objects, database N=%s, setting %s",
        len(queries),
        sum(len(bench.annotations_of(q)) for q in queries),
        settings.db_size,
        settings.setting,
    )

    results: list[MethodResult] = []
    for name, det in detectors.items():
        context = RunContext(
            seed=settings.seed,
            device=str(cfg.eval.device),
            work_dir=out_dir / "artefacts" / name,
            train_missing=bool(cfg.eval.train_missing),
            trainer=to_plain(cfg.trainer),
            cache_dir=cfg.cache_dir,
        )
        results.append(
            evaluate_method(
                name,
                det,
                bench,
                queries,
                databases,
                settings,
                context,
                progress=bool(cfg.eval.progress),
                spill_dir=out_dir / ".loc_spill",
            )
        )

    tables = [table_b(results), lcd_table(results), pixel_table(results), timing_table(results)]
    tables = [t for t in tables if t is not None]
    _write_table(tables[0], out_dir, "table_b")  # the other tables go to report.md and metrics.json
    _write_csv(per_object_rows(bench, results), out_dir / "per_object.csv")
    figures = [plot_accuracy(results, out_dir / "figures" / "accuracy_vs_x.png")]
    lcd_fig = plot_lcd_recall(results, out_dir / "figures" / "lcd_recall.png")
    if lcd_fig:
        figures.append(lcd_fig)
    n_over = min(int(cfg.eval.n_overlays), len(queries))
    over_ids = (
        [queries[int(i)] for i in np.unique(np.linspace(0, len(queries) - 1, n_over).round().astype(int))]
        if n_over
        else []
    )
    figures += write_overlays(bench, results, over_ids, out_dir / "overlays")
    loc_files = {}
    if cfg.eval.save_loc:
        for r in results:
            loc_files[r.name] = str(r.locs.save_npz(out_dir / "loc" / f"{r.name}.npz"))
    for r in results:
        r.locs.close()

    text = "\n\n".join(t.to_markdown() for t in tables) + "\n"
    (out_dir / "report.md").write_text(text, encoding="utf-8")
    metrics = {
        "benchmark": {
            "name": bench.info.get("name"),
            "root": str(bench.root),
            "n_queries": len(queries),
            "n_objects": results[0].topx.n_objects,
            "generated": report.generated,
            "load_s": report.seconds,
        },
        "protocol": {
            **{k: v for k, v in settings.__dict__.items() if k != "seed"},
            "fractions": list(settings.fractions),
            "thresholds": list(settings.thresholds),
            "recall_at": list(settings.recall_at),
        },
        "seed": settings.seed,
        "methods": {
            r.name: {
                "topx": r.topx.summary(),
                "lcd": r.lcd.summary() if r.lcd else None,
                "pixels": r.pixels.summary() if r.pixels else None,
                "timings": r.timings,
            }
            for r in results
        },
        "tables": {t.title: t.to_json() for t in tables},
        "files": {
            "table_b": ["table_b.md", "table_b.csv"],
            "per_object": "per_object.csv",
            "figures": [str(p.relative_to(out_dir)) for p in figures],
            "loc": loc_files,
        },
        "total_s": time.perf_counter() - t_start,
        "eval_s": time.perf_counter() - t_eval,
        "environment": environment(),
        "config": OmegaConf.to_container(cfg, resolve=True),
        "choices": _group_choices(),
    }
    (out_dir / "metrics.json").write_text(json.dumps(metrics, indent=1, default=str) + "\n", encoding="utf-8")
    print(text)
    print(f"outputs: {out_dir}")
    return metrics
