"""Figures of an eval run: accuracy vs top-X, LCD recall@K, LoC heat-map overlays (PNG).

Writes ``figures/accuracy_vs_x.png``, ``figures/lcd_recall.png`` (retrieving methods only) and
``overlays/query_<id>.png``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import cv2
import matplotlib

matplotlib.use("Agg")  # files only; never needs a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lcdicd_zoo.data.format_v1 import Benchmark, write_image  # noqa: E402
from lcdicd_zoo.data.preview import CHANGE_COLOURS, draw_query  # noqa: E402
from lcdicd_zoo.evaluation.protocol.engine import MethodResult  # noqa: E402
from lcdicd_zoo.evaluation.reports.tables import criterion_label  # noqa: E402
from lcdicd_zoo.tables import save_figure  # noqa: E402


def plot_accuracy(results: Sequence[MethodResult], path: Path) -> Path:
    first = results[0].topx
    fig, axes = plt.subplots(
        1, len(first.thresholds), figsize=(4.2 * len(first.thresholds), 3.4), squeeze=False
    )
    for ax, theta in zip(axes[0], first.thresholds, strict=True):
        for r in results:
            ax.plot(
                first.fractions,
                [r.topx.accuracy[x][theta] for x in first.fractions],
                marker="o",
                label=r.name,
            )
        ax.set_title(criterion_label(first.mode, theta))
        ax.set_xlabel("top-X [% of cells]")
        ax.set_ylabel("top-X,Y accuracy [%]")
        ax.set_ylim(0, 100)
        ax.set_xticks(list(first.fractions))
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    return save_figure(fig, path)


def plot_lcd_recall(results: Sequence[MethodResult], path: Path) -> Path | None:
    """The paper's "LCD performance" figure: recall@K of the GT reference per retrieving method."""
    rows = [r for r in results if r.lcd is not None]
    if not rows:
        return None
    fig, ax = plt.subplots(figsize=(4.5, 3.4))
    for r in rows:
        ks = sorted(r.lcd.recall_at)
        ax.plot(ks, [r.lcd.recall_at[k] for k in ks], marker="o", label=r.name)
    ax.set_xlabel("K (hypotheses)")
    ax.set_ylabel("recall@K [%]")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def heat(loc: np.ndarray, height: int) -> np.ndarray:
    """LoC map -> RGB heat map (min-max scaled per map: only the order within a map is shown)."""
    lo, hi = float(loc.min()), float(loc.max())
    scaled = (
        np.zeros_like(loc, dtype=np.uint8) if hi <= lo else ((loc - lo) / (hi - lo) * 255).astype(np.uint8)
    )
    rgb = cv2.cvtColor(cv2.applyColorMap(scaled, cv2.COLORMAP_INFERNO), cv2.COLOR_BGR2RGB)
    scale = height / loc.shape[0]
    return cv2.resize(rgb, (round(loc.shape[1] * scale), height), interpolation=cv2.INTER_NEAREST)


def overlay_sheet(
    bench: Benchmark, query_id: int, results: Sequence[MethodResult], height: int = 180
) -> np.ndarray:
    """query (GT boxes) | GT reference | LoC of each method with the GT boxes, one row."""
    q = bench.image(query_id)
    panels = [draw_query(bench, query_id, height)]
    ref = bench.load_image(bench.reference_of(query_id))
    panels.append(
        cv2.resize(ref, (round(ref.shape[1] * height / ref.shape[0]), height), interpolation=cv2.INTER_AREA)
    )
    s = height / q.height
    titles = ["query", "GT reference"]
    for r in results:
        img = heat(r.locs[query_id].numpy(), height)
        for a in bench.annotations_of(query_id):
            x0, y0, x1, y1 = (round(v * s) for v in a.xyxy)
            cv2.rectangle(img, (x0, y0), (max(x0, x1 - 1), max(y0, y1 - 1)), CHANGE_COLOURS[a.change], 1)
        panels.append(img)
        titles.append(r.name)
    band = 18
    out = []
    for p, title in zip(panels, titles, strict=True):
        top = np.full((band, p.shape[1], 3), 255, np.uint8)
        cv2.putText(top, title, (3, band - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
        out.append(np.concatenate([top, p], axis=0))
        out.append(np.full((height + band, 4, 3), 255, np.uint8))
    return np.concatenate(out[:-1], axis=1)


def write_overlays(
    bench: Benchmark, results: Sequence[MethodResult], query_ids: Sequence[int], out_dir: Path
) -> list[Path]:
    paths = []
    for qid in query_ids:
        path = out_dir / f"query_{qid}.png"
        write_image(path, overlay_sheet(bench, qid, results))
        paths.append(path)
    return paths


def overlay_queries(queries: Sequence[int], n: int) -> list[int]:
    """``n`` of the (sorted) query ids, evenly spread from the first to the last."""
    n = min(int(n), len(queries))
    if not n:
        return []
    return [queries[int(i)] for i in np.unique(np.linspace(0, len(queries) - 1, n).round().astype(int))]


def write_figures(
    bench: Benchmark, results: Sequence[MethodResult], queries: Sequence[int], n_overlays: int, out_dir: Path
) -> list[Path]:
    """Every figure of a run under ``out_dir`` (plots first, then ``n_overlays`` overlays); their paths."""
    figures = []
    if results[0].topx is not None:  # not on an LCD-only benchmark
        figures.append(plot_accuracy(results, out_dir / "figures" / "accuracy_vs_x.png"))
    lcd_fig = plot_lcd_recall(results, out_dir / "figures" / "lcd_recall.png")
    if lcd_fig:
        figures.append(lcd_fig)
    overlays = write_overlays(bench, results, overlay_queries(queries, n_overlays), out_dir / "overlays")
    return figures + overlays
