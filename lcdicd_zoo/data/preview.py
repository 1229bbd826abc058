"""Preview sheet: rows of query | GT reference, the query's changed boxes drawn and labelled."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from lcdicd_zoo.data.format_v1 import Benchmark, write_image

# RGB colours per change kind; chosen to stay distinct on sky, foliage and snow.
CHANGE_COLOURS = {
    "appeared": (255, 40, 40),
    "disappeared": (40, 160, 255),
    "replaced": (255, 210, 0),
    "changed": (230, 60, 230),
}
_FONT = cv2.FONT_HERSHEY_SIMPLEX


def _scaled(img: np.ndarray, height: int) -> tuple[np.ndarray, float]:
    s = height / img.shape[0]
    out = cv2.resize(img, (max(1, round(img.shape[1] * s)), height), interpolation=cv2.INTER_AREA)
    return out, s


def _label(
    img: np.ndarray, text: str, org: tuple[int, int], colour: tuple[int, int, int], scale: float
) -> None:
    thick = max(1, round(scale * 2))
    (tw, th), base = cv2.getTextSize(text, _FONT, scale, thick)
    x, y = org
    y = max(y, th + 2)
    cv2.rectangle(img, (x, y - th - 2), (x + tw + 2, y + base - 1), (0, 0, 0), -1)
    cv2.putText(img, text, (x + 1, y - 1), _FONT, scale, colour, thick, cv2.LINE_AA)


def draw_query(bench: Benchmark, query_id: int, height: int) -> np.ndarray:
    img, s = _scaled(bench.load_image(query_id), height)
    scale = max(0.3, height / 600)
    for a in bench.annotations_of(query_id):
        x0, y0, x1, y1 = (round(v * s) for v in a.xyxy)
        colour = CHANGE_COLOURS[a.change]
        cv2.rectangle(img, (x0, y0), (max(x0, x1 - 1), max(y0, y1 - 1)), colour, max(1, round(height / 150)))
        _label(img, f"{bench.category_name(a.category_id)}:{a.change[0]}", (x0, y0), colour, scale)
    return img


def preview_sheet(bench: Benchmark, n_queries: int = 8, row_height: int = 200) -> np.ndarray:
    """An RGB sheet of up to ``n_queries`` rows spread evenly over the queries (sorted by id)."""
    queries = sorted(bench.by_role("query"), key=lambda im: im.id)
    if not queries:
        raise ValueError(f"{bench.root}: the benchmark has no query images to preview")
    picks = np.unique(np.linspace(0, len(queries) - 1, num=min(n_queries, len(queries))).round().astype(int))
    rows = []
    scale = max(0.35, row_height / 500)
    for i in picks:
        q = queries[int(i)]
        ref = bench.image(bench.reference_of(q.id))
        left = draw_query(bench, q.id, row_height)
        right, _ = _scaled(bench.load_image(ref.id), row_height)
        _label(left, f"query {q.id} {q.session} place {q.place}", (2, row_height - 4), (255, 255, 255), scale)
        _label(
            right,
            f"GT ref {ref.id} {ref.session} place {ref.place}",
            (2, row_height - 4),
            (255, 255, 255),
            scale,
        )
        gap = np.full((row_height, 6, 3), 255, np.uint8)
        rows.append(np.concatenate([left, gap, right], axis=1))
    width = max(r.shape[1] for r in rows)
    rows = [np.pad(r, ((0, 6), (0, width - r.shape[1]), (0, 0)), constant_values=255) for r in rows]
    legend = np.full((max(24, row_height // 8), width, 3), 255, np.uint8)
    x = 4
    for kind, colour in CHANGE_COLOURS.items():
        _label(legend, kind, (x, legend.shape[0] - 6), colour, scale)
        x += cv2.getTextSize(kind, _FONT, scale, 1)[0][0] + 20
    return np.concatenate([legend, *rows], axis=0)


def write_preview(bench: Benchmark, path: Path, n_queries: int = 8, row_height: int = 200) -> Path:
    write_image(path, preview_sheet(bench, n_queries, row_height))
    return path
