"""``metrics.json`` of an eval run: benchmark, protocol, every method's results, files, environment."""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from importlib import metadata
from pathlib import Path
from typing import Any

import torch

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.source import LoadReport
from lcdicd_zoo.evaluation.protocol.engine import EvalSettings, MethodResult
from lcdicd_zoo.evaluation.protocol.temporal import TemporalResult
from lcdicd_zoo.tables import Table

_PACKAGES = (
    "lcdicd_zoo",
    "torch",
    "torchvision",
    "lightning",
    "hydra-core",
    "omegaconf",
    "numpy",
    "opencv-python-headless",
    "scikit-learn",
    "matplotlib",
)


def cpu_model() -> str | None:
    """The CPU model name (Linux /proc/cpuinfo), else what ``platform`` says."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def environment() -> dict[str, Any]:
    """Package versions and hardware."""
    versions = {}
    for pkg in _PACKAGES:
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": cpu_model(),
        "cpu_count": os.cpu_count(),
        "torch_threads": torch.get_num_threads(),
        "cuda": torch.cuda.get_device_name(0) if torch.cuda.is_available() else None,
        "packages": versions,
    }


def build_metrics(
    *,
    bench: Benchmark,
    load_report: LoadReport,
    queries: Sequence[int],
    settings: EvalSettings,
    results: Sequence[MethodResult],
    tables: Sequence[Table],
    files: Mapping[str, Any],
    t_start: float,
    t_eval: float,
    config: Any,
    choices: Mapping[str, str],
) -> dict[str, Any]:
    """The JSON-ready record of one run. ``t_start`` / ``t_eval`` are ``time.perf_counter()`` stamps
    taken before and after loading the benchmark; ``config`` is the resolved run config."""
    return {
        "benchmark": {
            "name": bench.info.get("name"),
            "root": str(bench.root),
            "n_queries": len(queries),
            "n_objects": results[0].topx.n_objects if results[0].topx else 0,
            "changes_annotated": bench.changes_annotated,
            "generated": load_report.generated,
            "load_s": load_report.seconds,
        },
        "protocol": {
            **{k: v for k, v in settings.__dict__.items() if k not in ("seed", "field_metrics", "temporal")},
            "field": asdict(settings.field_metrics),
            # only when asked for, so that a run without it writes what it wrote before the option existed
            **({"temporal": asdict(settings.temporal)} if settings.temporal.enabled else {}),
            "fractions": list(settings.fractions),
            "thresholds": list(settings.thresholds),
            "recall_at": list(settings.recall_at),
        },
        "seed": settings.seed,
        "methods": {
            r.name: {
                "topx": r.topx.summary() if r.topx else None,
                "lcd": r.lcd.summary() if r.lcd else None,
                "pixels": r.pixels.summary() if r.pixels else None,
                "timings": r.timings,
                "field": r.field_metrics.summary() if r.field_metrics else None,
                **({"diagnostics": r.diagnostics} if r.diagnostics else {}),
                **({"temporal": temporal_summary(r.temporal)} if r.temporal is not None else {}),
            }
            for r in results
        },
        "tables": {t.title: t.to_json() for t in tables},
        "files": dict(files),
        "total_s": time.perf_counter() - t_start,
        "eval_s": time.perf_counter() - t_eval,
        "environment": environment(),
        "config": config,
        "choices": dict(choices),
    }


def temporal_summary(temporal: TemporalResult | str) -> dict[str, Any]:
    """``methods.<name>.temporal`` in metrics.json: the measured agreement, or why it was not measured."""
    return {"skipped": temporal} if isinstance(temporal, str) else temporal.summary()


def write_metrics(metrics: Mapping[str, Any], path: Path) -> None:
    path.write_text(json.dumps(metrics, indent=1, default=str) + "\n", encoding="utf-8")
