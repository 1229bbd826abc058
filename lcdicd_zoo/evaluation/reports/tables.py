"""Result tables of an eval run (the paper's Table B layout, LCD, pixel metrics, the field's metrics,
time) and per-object rows.

Writes ``table_b.md`` / ``table_b.csv`` (not on an LCD-only benchmark), ``report.md`` (every table)
and ``per_object.csv``.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.evaluation.protocol.engine import MethodResult
from lcdicd_zoo.evaluation.protocol.temporal import TemporalResult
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


def pixel_table(results: Sequence[MethodResult], masks: bool = False) -> Table | None:
    rows = [r for r in results if r.pixels is not None]
    if not rows:
        return None
    against = "GT regions (segmentation where given, else box)" if masks else "box masks"
    table = Table(
        f"Pixel AUROC / AP of the LoC against {against}",
        ["method", "AUROC", "AP", "positive px", "negative px"],
        digits=3,
    )
    for r in rows:
        p = r.pixels
        table.rows.append([r.name, float(p.auroc), float(p.ap), p.n_pos, p.n_neg])
    return table


def _percent(v: float) -> float:
    return 100.0 * v


def field_pixel_tables(results: Sequence[MethodResult]) -> list[Table]:
    """Pixel P / R / F1 / IoU [%] at the fixed threshold and F1max, one table per convention."""
    rows = [r for r in results if r.field_metrics is not None]
    if not rows:
        return []
    px = rows[0].field_metrics.pixels
    at = f"at LoC >= lo + {px.tau:g} (hi - lo); F1max over {px.num_bins} thresholds"
    columns = ["method", "P", "R", "F1", "IoU", "F1max", "tau at F1max"]
    glob = Table(
        f"Pixel metrics [%], dataset-global confusion matrix (as open-cd / torchange): {at}",
        columns,
        digits=1,
    )
    per = Table(f"Pixel metrics [%], per-image mean, 0/0 = 0 (as C-3PO): {at}", list(columns), digits=1)
    for r in rows:
        p = r.field_metrics.pixels
        g, i = p.global_, p.per_image
        glob.rows.append(
            [
                r.name,
                *(_percent(g[k]) for k in ("precision", "recall", "f1", "iou")),
                _percent(p.f1max_global["f1"]),
                f"{p.f1max_global['tau']:.3f}",
            ]
        )
        per.rows.append(
            [
                r.name,
                *(_percent(i[k]) for k in ("precision", "recall", "f1", "iou")),
                _percent(p.f1max_per_image["f1"]),
                f"{p.f1max_per_image['tau']:.3f}",
            ]
        )
    return [glob, per]


def field_region_table(results: Sequence[MethodResult]) -> Table | None:
    """AUPRO and box (and mask) AP per method."""
    rows = [r for r in results if r.field_metrics is not None]
    if not rows:
        return None
    f = rows[0].field_metrics
    masks = f.ap.region_ap is not None
    iou = f"{f.ap.iou_threshold:g}"
    aps = f"box AP@{iou}" + (f" and mask AP@{iou}" if masks else "")
    table = Table(
        f"AUPRO (FPR <= {f.aupro.fpr_limit:g}) and {aps} (VOC all-points, class-agnostic; detections: "
        f"components of LoC >= lo + {f.ap.tau:g} (hi - lo), score = max LoC)",
        ["method", "AUPRO", "box AP", *(["mask AP"] if masks else []), "detections", "objects"],
        digits=3,
    )
    for r in rows:
        m = r.field_metrics
        table.rows.append(
            [
                r.name,
                m.aupro.aupro,
                m.ap.box_ap,
                *([m.ap.region_ap] if masks else []),
                m.ap.n_detections,
                m.ap.n_objects,
            ]
        )
    return table


def temporal_table(results: Sequence[MethodResult]) -> Table | None:
    """``eval.temporal``: each method's agreement with itself when the pair is swapped (§7.1)."""
    rows = [r for r in results if r.temporal is not None]
    if not rows:
        return None
    measured = [r.temporal for r in rows if isinstance(r.temporal, TemporalResult)]
    pct = f"{100 * measured[0].top_fraction:g}" if measured else "top"
    table = Table(
        "Temporal consistency (gt_viewpoint; the pair swapped, its map warped back to the query)",
        ["method", "pairs", f"IoU of top-{pct}%", "pixel AUROC (q, r)", "pixel AUROC (r, q)", "unwarped"],
        digits=3,
    )
    for r in rows:
        t = r.temporal
        if isinstance(t, TemporalResult):
            table.rows.append(
                [
                    r.name,
                    t.pairs,
                    t.iou,
                    *(_or_dash(v) for v in (t.auroc_forward, t.auroc_swapped)),
                    t.unwarped,
                ]
            )
        else:
            table.rows.append([r.name, "-", "-", "-", "-", f"not measured: {t}"])
    return table


def _or_dash(v: float | None) -> float | str:
    return "-" if v is None else v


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
        if res is None:  # an LCD-only benchmark has no objects
            continue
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


def result_tables(results: Sequence[MethodResult], masks: bool = False) -> list[Table]:
    """Table B (when objects are annotated), then the LCD, pixel, field and time tables (those that
    apply), in report order; ``masks``: the pixel labels come from segmentation masks."""
    tables = [
        table_b(results) if results[0].topx is not None else None,
        lcd_table(results),
        pixel_table(results, masks),
        *field_pixel_tables(results),
        field_region_table(results),
        temporal_table(results),
        timing_table(results),
    ]
    return [t for t in tables if t is not None]


def report_text(tables: Sequence[Table]) -> str:
    """``report.md``: every table's Markdown, separated by blank lines."""
    return "\n\n".join(t.to_markdown() for t in tables) + "\n"


def write_tables(tables: Sequence[Table], out_dir: Path, *, table_b_first: bool = True) -> None:
    """Table B (the first table, when there is one) as ``table_b.md`` and ``table_b.csv``; all of
    them as ``report.md``."""
    if table_b_first:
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
