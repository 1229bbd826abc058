"""Tables that aggregate a Hydra sweep's jobs (their ``metrics.json``): Table A and the ablation table.

Each is written by a Hydra callback at the end of the multirun (``hydra.callbacks`` in the
experiment file) and can be rebuilt later with :func:`write_table_a` / :func:`write_comparison`.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback

from lcdicd_zoo.tables import Table

log = logging.getLogger(__name__)

VARIANT_LABEL = {"generic": "generic", "season_specific": "season-specific"}


def table_a(job_metrics: list[dict[str, Any]], threshold: float = 0.5, method: str = "ae_baseline") -> Table:
    """Columns ordered generic before season-specific, then by k; one column per job."""
    cols = []
    for m in job_metrics:
        ae = m["config"]["ae_baseline"]
        cols.append((0 if ae["variant"] == "generic" else 1, int(ae["k"]), ae["variant"], m))
    cols.sort(key=lambda c: (c[0], c[1]))
    first = cols[0][3]["methods"][method]["topx"]
    fractions = first["fractions"]
    crit = "coverage" if first["mode"] == "coverage" else "IoU"
    table = Table(
        f"Top-X accuracy [%] of the AE baseline ({crit} >= {100 * threshold:g}%, "
        f"{cols[0][3]['protocol']['setting']}), {cols[0][3]['benchmark']['name']}",
        ["top-X", *[f"{VARIANT_LABEL[v]}, k={k}" for _, k, v, _ in cols]],
        digits=1,
    )
    key = f"{threshold:g}"
    for x in fractions:
        xs = f"{x:g}"
        table.rows.append(
            [f"{xs}%", *[float(c[3]["methods"][method]["topx"]["accuracy"][xs][key]) for c in cols]]
        )
    return table


def load_jobs(sweep_dir: Path) -> list[dict[str, Any]]:
    """The ``metrics.json`` of every job folder under ``sweep_dir``, in job-number order."""
    paths = sorted(sweep_dir.glob("*/metrics.json"), key=lambda p: (len(p.parent.name), p.parent.name))
    if not paths:
        raise FileNotFoundError(f"{sweep_dir}: no job metrics.json to aggregate")
    return [json.loads(p.read_text(encoding="utf-8")) for p in paths]


def _write(table: Table, sweep_dir: Path, stem: str) -> list[Path]:
    paths = []
    for suffix, text in ((".md", table.to_markdown() + "\n"), (".csv", table.to_csv())):
        path = sweep_dir / f"{stem}{suffix}"
        path.write_text(text, encoding="utf-8")
        paths.append(path)
    print(table.to_markdown())
    return paths


def write_table_a(sweep_dir: Path) -> list[Path]:
    """Write ``table_a.md/.csv`` (first threshold) and ``table_a_<θ%>.md/.csv`` (the others)."""
    metrics = load_jobs(sweep_dir)
    written = []
    thresholds = metrics[0]["protocol"]["thresholds"]
    for i, theta in enumerate(thresholds):
        stem = "table_a" if i == 0 else f"table_a_{100 * float(theta):g}"
        written += _write(table_a(metrics, threshold=float(theta)), sweep_dir, stem)
    return written


COMPONENTS = ("proposal", "fusion", "pooling", "feature")


def _component(job: dict[str, Any], group: str) -> str:
    """The config-group option of a component (recorded by eval), else its ``_target_`` class, shortened."""
    if group in job.get("choices", {}):
        return job["choices"][group]
    target = str(job["config"][group].get("_target_", "?")).rsplit(".", 1)[-1]
    for suffix in ("Proposals", "Fusion", "Pooling", "Feature"):
        target = target.removesuffix(suffix)
    return target.lower()


def comparison_table(job_metrics: list[dict[str, Any]], method: str = "lcdicd") -> Table:
    """Rows: one configuration per job; columns: top-X at both thresholds, LCD recall@1, ms/query."""
    first = job_metrics[0]["methods"][method]["topx"]
    crit = "cov" if first["mode"] == "coverage" else "IoU"
    acc_cols = [(x, t) for t in first["thresholds"] for x in first["fractions"]]
    table = Table(
        f"Ablation of {method} on {job_metrics[0]['benchmark']['name']} (top-X,Y accuracy [%])",
        [*COMPONENTS, *[f"top-{x:g}% {crit}>={100 * t:g}%" for x, t in acc_cols], "LCD R@1", "ms/query"],
        digits=1,
    )
    for m in job_metrics:
        res = m["methods"][method]
        acc = res["topx"]["accuracy"]
        r1 = res["lcd"]["recall_at"].get("1") if res.get("lcd") else None
        table.rows.append(
            [
                *[_component(m, g) for g in COMPONENTS],
                *[float(acc[f"{x:g}"][f"{t:g}"]) for x, t in acc_cols],
                float(r1) if r1 is not None else "-",
                float(res["timings"]["predict_ms_per_query"]),
            ]
        )
    return table


def write_comparison(sweep_dir: Path, method: str = "lcdicd") -> list[Path]:
    return _write(comparison_table(load_jobs(sweep_dir), method), sweep_dir, "ablation")


class TableACallback(Callback):
    """At the end of a multirun, aggregate its jobs into Table A."""

    def on_multirun_end(self, config, **kwargs: Any) -> None:
        for path in write_table_a(Path(config.hydra.sweep.dir)):
            log.info("Table A: %s", path)


class ComparisonCallback(Callback):
    """At the end of a multirun, aggregate its jobs into one comparison table of ``method``."""

    def __init__(self, method: str = "lcdicd") -> None:
        self.method = method

    def on_multirun_end(self, config, **kwargs: Any) -> None:
        for path in write_comparison(Path(config.hydra.sweep.dir), self.method):
            log.info("ablation table: %s", path)
