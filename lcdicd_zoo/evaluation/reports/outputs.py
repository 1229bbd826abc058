"""Every output of an eval run, in the order they are written, each by the report module that owns it.

Tables and ``report.md`` and the per-object CSV (:mod:`.tables`), figures and overlays (:mod:`.figures`),
the LoC maps (``eval.save_loc``: the results' own stores), ``metrics.json`` (:mod:`.run_metrics`) and
the printed report.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.source import LoadReport
from lcdicd_zoo.evaluation.metrics.regions import uses_segmentation
from lcdicd_zoo.evaluation.protocol.engine import EvalSettings, MethodResult
from lcdicd_zoo.evaluation.reports.figures import write_figures
from lcdicd_zoo.evaluation.reports.run_metrics import build_metrics, write_metrics
from lcdicd_zoo.evaluation.reports.tables import report_text, result_tables, write_per_object, write_tables


def write_run(
    out_dir: Path,
    *,
    bench: Benchmark,
    load_report: LoadReport,
    queries: Sequence[int],
    settings: EvalSettings,
    results: Sequence[MethodResult],
    n_overlays: int,
    save_loc: bool,
    t_start: float,
    t_eval: float,
    config: Any,
    choices: Mapping[str, str],
    refused: Mapping[str, str] | None = None,
    train_data: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Write every output of one run into ``out_dir`` and print its report; returns the metrics.
    Releases the results' LoC maps.

    ``n_overlays`` / ``save_loc``: ``eval.n_overlays`` / ``eval.save_loc``; ``t_start`` / ``t_eval``,
    ``config`` and ``choices``: as :func:`~.run_metrics.build_metrics` takes them; ``refused``: the
    methods that did not run and why, kept in ``metrics.json`` and printed; ``train_data``:
    cross-domain, where the learned parts come from (every table's title says so, and
    ``metrics.json`` keeps it)."""
    tables = result_tables(results, masks=uses_segmentation(bench, queries))
    if train_data:  # cross-domain: every table says where the learned parts come from
        for t in tables:
            t.title += f"; learned parts trained on {train_data['name']}"
    has_table_b = results[0].topx is not None
    write_tables(tables, out_dir, table_b_first=has_table_b)
    write_per_object(bench, results, out_dir / "per_object.csv")
    figures = write_figures(bench, results, queries, n_overlays, out_dir)
    loc_files: dict[str, str] = {}
    if save_loc:
        for r in results:
            loc_files[r.name] = str(r.locs.save_npz(out_dir / "loc" / f"{r.name}.npz"))
    for r in results:
        r.locs.close()
    files = {
        "table_b": ["table_b.md", "table_b.csv"] if has_table_b else [],
        "per_object": "per_object.csv",
        "figures": [str(p.relative_to(out_dir)) for p in figures],
        "loc": loc_files,
    }
    metrics = build_metrics(
        bench=bench,
        load_report=load_report,
        queries=queries,
        settings=settings,
        results=results,
        tables=tables,
        files=files,
        t_start=t_start,
        t_eval=t_eval,
        config=config,
        choices=choices,
    )
    if refused:
        metrics["refused"] = dict(refused)
    if train_data:
        metrics["train_data"] = train_data
    write_metrics(metrics, out_dir / "metrics.json")
    print(report_text(tables))
    for name, why in (refused or {}).items():
        print(f"{name}: {why}")
    print(f"outputs: {out_dir}")
    return metrics
