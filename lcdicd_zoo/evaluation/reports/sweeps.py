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


def training_minutes(res: dict[str, Any]) -> float:
    """Minutes the trained models a job used took to train, each as its cache entry recorded when it was
    trained (a cached model counts too); 0 for a training-free configuration."""
    return sum(v for k, v in res["timings"].items() if k.startswith("training_s/")) / 60.0


def comparison_table(job_metrics: list[dict[str, Any]], method: str = "lcdicd") -> Table:
    """Rows: one configuration per job; columns: top-X at both thresholds, LCD recall@1 and @5, pixel
    AUROC, ms per query and training minutes."""
    first = job_metrics[0]["methods"][method]["topx"]
    crit = "cov" if first["mode"] == "coverage" else "IoU"
    acc_cols = [(x, t) for t in first["thresholds"] for x in first["fractions"]]
    arm = any("ablation_arm" in m.get("choices", {}) for m in job_metrics)
    table = Table(
        f"Ablation of {method} on {job_metrics[0]['benchmark']['name']} (top-X,Y accuracy [%])",
        [
            *(["arm"] if arm else []),
            *COMPONENTS,
            *[f"top-{x:g}% {crit}>={100 * t:g}%" for x, t in acc_cols],
            "LCD R@1",
            "LCD R@5",
            "AUROC",
            "ms/query",
            "training min",
        ],
        digits=1,
    )
    for m in job_metrics:
        res = m["methods"][method]
        acc = res["topx"]["accuracy"]
        recall = res["lcd"]["recall_at"] if res.get("lcd") else {}
        auroc = (res.get("pixels") or {}).get("auroc")
        table.rows.append(
            [
                *([m.get("choices", {}).get("ablation_arm", "-")] if arm else []),
                *[_component(m, g) for g in COMPONENTS],
                *[float(acc[f"{x:g}"][f"{t:g}"]) for x, t in acc_cols],
                *[float(recall[k]) if recall.get(k) is not None else "-" for k in ("1", "5")],
                f"{auroc:.3f}" if auroc is not None else "-",
                float(res["timings"]["predict_ms_per_query"]),
                training_minutes(res),
            ]
        )
    return table


def write_comparison(sweep_dir: Path, method: str = "lcdicd") -> list[Path]:
    return _write(comparison_table(load_jobs(sweep_dir), method), sweep_dir, "ablation")


#: options that read the ground truth: shown as ceilings, never chosen
ORACLES = {("proposal", "gt")}


def mean_accuracy(res: dict[str, Any]) -> float:
    """The mean of a job's top-X accuracies over every X and threshold (the selection criterion)."""
    values = [float(v) for per_x in res["topx"]["accuracy"].values() for v in per_x.values()]
    return sum(values) / len(values)


def best_per_axis(
    job_metrics: list[dict[str, Any]], n: int = 2, method: str = "lcdicd"
) -> dict[str, list[str]]:
    """Stage 1's choice for stage 2: per axis the ``n`` options of highest :func:`mean_accuracy` among
    the jobs that differ from the ``paper`` arm in that axis alone (the paper's own option included);
    oracles are never chosen; ties keep the earlier job."""
    paper = [m for m in job_metrics if m.get("choices", {}).get("ablation_arm") == "paper"]
    if len(paper) != 1:
        raise ValueError(f"a stage-1 sweep has exactly one `paper` arm, found {len(paper)}")
    base = {g: _component(paper[0], g) for g in COMPONENTS}
    scored: dict[str, list[tuple[float, int, str]]] = {g: [] for g in COMPONENTS}
    for i, m in enumerate(job_metrics):
        comps = {g: _component(m, g) for g in COMPONENTS}
        changed = [g for g in COMPONENTS if comps[g] != base[g]]
        axes = COMPONENTS if not changed else changed if len(changed) == 1 else ()
        for g in axes:
            if (g, comps[g]) not in ORACLES:
                scored[g].append((-mean_accuracy(m["methods"][method]), i, comps[g]))
    return {g: [opt for _, _, opt in sorted(rows)[:n]] for g, rows in scored.items()}


def stage2_overrides(best: dict[str, list[str]]) -> str:
    """The sweep overrides of stage 2 (``+experiment=ablation_best``) for :func:`best_per_axis`'s choice."""
    return " ".join(f"{g}={','.join(opts)}" for g, opts in best.items())


def write_best(sweep_dir: Path, n: int = 2, method: str = "lcdicd") -> Path:
    """Write ``ablation_best.txt``: the best ``n`` options per axis and the stage-2 overrides."""
    best = best_per_axis(load_jobs(sweep_dir), n, method)
    lines = [f"{g}: {', '.join(opts)}" for g, opts in best.items()]
    path = sweep_dir / "ablation_best.txt"
    path.write_text(
        "# best options per axis by mean top-X accuracy (every X, both thresholds); oracles excluded\n"
        + "\n".join(lines)
        + f"\n# stage 2: python -m lcdicd_zoo eval +experiment=ablation_best {stage2_overrides(best)}\n",
        encoding="utf-8",
    )
    print(path.read_text(encoding="utf-8"), end="")
    return path


class TableACallback(Callback):
    """At the end of a multirun, aggregate its jobs into Table A."""

    def on_multirun_end(self, config, **kwargs: Any) -> None:
        for path in write_table_a(Path(config.hydra.sweep.dir)):
            log.info("Table A: %s", path)


class ComparisonCallback(Callback):
    """At the end of a multirun, aggregate its jobs into one comparison table of ``method``."""

    def __init__(self, method: str = "lcdicd", best: int = 0) -> None:
        self.method, self.best = method, int(best)

    def on_multirun_end(self, config, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        for path in write_comparison(sweep_dir, self.method):
            log.info("ablation table: %s", path)
        if self.best:  # a one-factor-at-a-time sweep (stage 1): its choice for stage 2
            log.info("best options per axis: %s", write_best(sweep_dir, self.best, self.method))
