"""Result tables of an eval run (the paper's Table B layout, LCD, pixel metrics, time) and per-object rows.

Writes ``table_b.md`` / ``table_b.csv``, ``report.md`` (every table) and ``per_object.csv``.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.evaluation.engine import MethodResult
from lcdicd_zoo.tables import Table


def _pct(theta: float) -> str:
    return f"{100 * theta:g}"


def criterion_label(mode: str, theta: float) -> str:
    return f"{'cov' if mode == 'coverage' else 'IoU'}>={_pct(theta)}%"


def table_b(results: Sequence[MethodResult]) -> Table:
    """Rows top-X %; columns per threshold per method (the paper's Table B), top-X,Y accuracy in %."""
    first = results[0].topx
    columns = ["top-X"]
    for theta in first.thresholds:
        columns += [f"{r.name}, {criterion_label(first.mode, theta)}" for r in results]
    table = Table(
        f"Top-X,Y accuracy [%] ({first.n_objects} changed objects in {first.n_queries} queries, "
        f"{first.mode} mode, {first.cell_px}-px cells)",
        columns,
        digits=1,
    )
    for x in first.fractions:
        row: list[Any] = [f"{x:g}%"]
        for theta in first.thresholds:
            row += [float(r.topx.accuracy[x][theta]) for r in results]
        table.rows.append(row)
    return table


def lcd_table(results: Sequence[MethodResult]) -> Table | None:
    rows = [r for r in results if r.lcd is not None]
    if not rows:
        return None
    ks = list(rows[0].lcd.recall_at)
    table = Table(
        "LCD: recall@K [%] of the GT reference, mean GT rank",
        ["method", *[f"R@{k}" for k in ks], "mean rank", "GT not returned"],
        digits=1,
    )
    for r in rows:
        table.rows.append(
            [
                r.name,
                *[float(r.lcd.recall_at[k]) for k in ks],
                r.lcd.mean_rank if r.lcd.mean_rank is not None else "-",
                r.lcd.n_missing,
            ]
        )
    return table


def pixel_table(results: Sequence[MethodResult]) -> Table | None:
    rows = [r for r in results if r.pixels is not None]
    if not rows:
        return None
    table = Table(
        "Pixel AUROC / AP of the LoC against box masks",
        ["method", "AUROC", "AP", "positive px", "negative px"],
        digits=3,
    )
    for r in rows:
        p = r.pixels
        table.rows.append([r.name, float(p.auroc), float(p.ap), p.n_pos, p.n_neg])
    return table


def timing_table(results: Sequence[MethodResult]) -> Table:
    """Prepare, predict per query, each method's own stages per query, and (LCD + ICD) / LCD."""
    prefix = "stage_ms_per_query/"
    stages = sorted({k[len(prefix) :] for r in results for k in r.timings if k.startswith(prefix)})
    latency = ["latency_ms/p50", "latency_ms/p95", "latency_ms/max"]
    columns = [
        "method", "prepare [s]", "predict [ms/query]", *[f"{s} [ms/query]" for s in stages],
        "p50 / p95 / max [ms]",
    ]  # fmt: skip
    with_ratio = {"lcd", "icd"} <= set(stages)
    table = Table("Time", [*columns, *(["(LCD+ICD)/LCD"] if with_ratio else []), "protocol [s]"], digits=2)
    for r in results:
        t = r.timings
        row = [r.name, t["prepare_s"], t["predict_ms_per_query"], *[t.get(prefix + s, "-") for s in stages]]
        row.append(" / ".join(f"{t[k]:.1f}" for k in latency) if latency[0] in t else "-")
        if with_ratio:
            lcd, icd = t.get(prefix + "lcd"), t.get(prefix + "icd")
            row.append((lcd + icd) / lcd if lcd and icd is not None else "-")
        table.rows.append([*row, t["protocol_s"]])
    return table


def per_object_rows(bench: Benchmark, results: Sequence[MethodResult]) -> list[dict[str, Any]]:
    """One row per annotated object per method: box, category, change kind, coverage and detection per X."""
    rows = []
    for r in results:
        res = r.topx
        anns = {a.id: a for a in bench.annotations}
        for j in range(res.n_objects):
            ann = anns[res.annotation_id[j]]
            x, y, w, h = ann.bbox
            row: dict[str, Any] = {
                "method": r.name,
                "query_id": int(res.query_id[j]),
                "reference_id": bench.reference_of(int(res.query_id[j])),
                "annotation_id": ann.id,
                "category": bench.category_name(ann.category_id),
                "change": ann.change,
                "x": x,
                "y": y,
                "w": w,
                "h": h,
                "box_px": int(res.box_px[j]),
            }
            for a, frac in enumerate(res.fractions):
                row[f"coverage@{frac:g}"] = round(float(res.coverage[j, a]), 6)
                if res.iou is not None:
                    row[f"iou@{frac:g}"] = round(float(res.iou[j, a]), 6)
                for b, theta in enumerate(res.thresholds):
                    row[f"detected@{frac:g}/{theta:g}"] = int(res.detected[j, a, b])
            rows.append(row)
    return rows


def result_tables(results: Sequence[MethodResult]) -> list[Table]:
    """Table B, then the LCD, pixel and time tables (those that apply), in report order."""
    tables = [table_b(results), lcd_table(results), pixel_table(results), timing_table(results)]
    return [t for t in tables if t is not None]


def report_text(tables: Sequence[Table]) -> str:
    """``report.md``: every table's Markdown, separated by blank lines."""
    return "\n\n".join(t.to_markdown() for t in tables) + "\n"


def write_tables(tables: Sequence[Table], out_dir: Path) -> None:
    """Table B (the first table) as ``table_b.md`` and ``table_b.csv``; all of them as ``report.md``."""
    (out_dir / "table_b.md").write_text(tables[0].to_markdown() + "\n", encoding="utf-8")
    (out_dir / "table_b.csv").write_text(tables[0].to_csv(), encoding="utf-8")
    (out_dir / "report.md").write_text(report_text(tables), encoding="utf-8")


def write_per_object(bench: Benchmark, results: Sequence[MethodResult], path: Path) -> None:
    """``per_object.csv``: the rows of :func:`per_object_rows`."""
    rows = per_object_rows(bench, results)
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["method"])
        writer.writeheader()
        writer.writerows(rows)
