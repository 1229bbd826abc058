"""Summary statistics of a benchmark: what ``python -m lcdicd_zoo benchmark`` prints and saves."""

from __future__ import annotations

from collections import Counter

import numpy as np
import torch

from lcdicd_zoo.data.boxes import box_mask
from lcdicd_zoo.data.format_v1 import CHANGE_KINDS, CHANGE_KINDS_1_0, ROLES, Benchmark
from lcdicd_zoo.tables import Table

BOX_QUANTILES = (0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0)


def _sessions(bench: Benchmark) -> list[str]:
    # Seasons in their natural order first, then any other session names sorted.
    order = ["WI", "SP", "SU", "AU"]
    names = {im.session for im in bench.images}
    return [s for s in order if s in names] + sorted(names - set(order))


def images_table(bench: Benchmark) -> Table:
    sessions = _sessions(bench)
    counts = Counter((im.role, im.session) for im in bench.images)
    places = {r: {im.place for im in bench.images if im.role == r and im.place is not None} for r in ROLES}
    t = Table("Images per role and session", ["role", *sessions, "total", "places"])
    for role in ROLES:
        row = [counts[(role, s)] for s in sessions]
        t.rows.append([role, *row, sum(row), len(places[role])])
    total = [sum(counts[(r, s)] for r in ROLES) for s in sessions]
    t.rows.append(["all", *total, sum(total), len(set().union(*places.values()))])
    return t


def pairings_table(bench: Benchmark) -> Table:
    """Pairs per (query session, reference session), with the number of annotated objects."""
    keys = [(bench.image(p.query_id).session, bench.image(p.reference_id).session) for p in bench.pairs]
    counts = [len(bench.annotations_of(p.query_id)) for p in bench.pairs]
    title = "Pairs per season pairing (query -> reference): pairs / changed objects"
    return _pairing_table(bench, title, keys, counts)


def train_pairings_table(bench: Benchmark) -> Table:
    """Train pairs (1.3) per (query session, reference session), with the number of their changes."""
    keys = [(bench.image(p.query_id).session, bench.image(p.reference_id).session) for p in bench.train_pairs]
    counts = [len(p.changes) for p in bench.train_pairs]
    title = "Train pairs per season pairing (query -> reference): pairs / changed objects"
    return _pairing_table(bench, title, keys, counts)


def _pairing_table(bench: Benchmark, title: str, keys: list[tuple[str, str]], counts: list[int]) -> Table:
    sessions = _sessions(bench)
    n_pairs: Counter = Counter(keys)
    n_obj: Counter = Counter()
    for key, n in zip(keys, counts, strict=True):
        n_obj[key] += n
    t = Table(title, ["query \\ ref", *sessions])
    for q in sessions:
        t.rows.append(
            [
                q,
                *[
                    f"{n_pairs[(q, r)]} / {n_obj[(q, r)]}" if q != r or n_pairs[(q, r)] else "-"
                    for r in sessions
                ],
            ]
        )
    return t


def objects_table(bench: Benchmark) -> Table:
    """Annotations per category and change kind (the three paper kinds always, ``changed`` when used)."""
    counts = Counter((a.category_id, a.change) for a in bench.change_annotations)
    used = {a.change for a in bench.change_annotations}
    kinds = [k for k in CHANGE_KINDS if k in CHANGE_KINDS_1_0 or k in used]
    t = Table("Changed objects per category and change kind", ["category", *kinds, "total"])
    for c in bench.categories:
        row = [counts[(c.id, k)] for k in kinds]
        t.rows.append([c.name, *row, sum(row)])
    totals = [sum(counts[(c.id, k)] for c in bench.categories) for k in kinds]
    t.rows.append(["all", *totals, sum(totals)])
    return t


def box_fractions(bench: Benchmark) -> np.ndarray:
    """Each annotated change box's area as % of its image's area (train object boxes left out)."""
    return np.array(
        [
            100.0 * a.bbox[2] * a.bbox[3] / (bench.image(a.image_id).width * bench.image(a.image_id).height)
            for a in bench.change_annotations
        ],
        dtype=np.float64,
    )


def changed_area_fractions(bench: Benchmark) -> np.ndarray:
    """Per query: % of pixels inside at least one annotated box (the protocol's pixel rule)."""
    out = []
    for q in bench.by_role("query"):
        boxes = torch.tensor([a.bbox for a in bench.annotations_of(q.id)]).reshape(-1, 4)
        out.append(100.0 * float(box_mask(boxes, q.height, q.width).float().mean()))
    return np.array(out, dtype=np.float64)


def box_size_table(bench: Benchmark) -> Table:
    t = Table(
        "Box size and changed area, % of image area",
        [
            "statistic",
            *[f"q{int(q * 100):02d}" if 0 < q < 1 else ("min" if q == 0 else "max") for q in BOX_QUANTILES],
            "mean",
        ],
    )
    for label, values in (
        ("box area", box_fractions(bench)),
        ("changed area per query", changed_area_fractions(bench)),
    ):
        if values.size:
            t.rows.append(
                [label, *[float(np.quantile(values, q)) for q in BOX_QUANTILES], float(values.mean())]
            )
        else:
            t.rows.append([label, *["-"] * (len(BOX_QUANTILES) + 1)])
    return t


def summarize(bench: Benchmark) -> list[Table]:
    """Every table; the train pairs' one only where the benchmark has train pairs (1.3)."""
    train = [train_pairings_table(bench)] if bench.train_pairs else []
    return [images_table(bench), pairings_table(bench), *train, objects_table(bench), box_size_table(bench)]


def report_text(bench: Benchmark, how: str, extra: list[str] | None = None) -> str:
    """The Markdown summary ``benchmark`` and ``convert`` print: a header, then every table."""
    annotated = f"{len(bench.change_annotations)}" if bench.changes_annotated else "none (LCD-only benchmark)"
    n_pairs, n_train = len(bench.train_pairs), sum(len(p.changes) for p in bench.train_pairs)
    lines = [
        f"# Benchmark {bench.info.get('name', bench.root.name)}",
        "",
        f"- folder: `{bench.root}` ({how})",
        f"- images: {len(bench.images)}; resolution: {resolution_line(bench)}",
        f"- queries: {len(bench.by_role('query'))}; annotated changed objects: {annotated}",
        f"- format version: {bench.info.get('version')}",
        *([f"- train object boxes: {len(bench.object_annotations)}"] if bench.object_annotations else []),
        *([f"- train pairs: {len(bench.train_pairs)}; their changed objects: {n_train}"] if n_pairs else []),
        *(extra or []),
    ]
    return "\n".join(lines) + "\n\n" + "\n\n".join(t.to_markdown() for t in summarize(bench)) + "\n"


def resolution_line(bench: Benchmark) -> str:
    sizes = Counter((im.width, im.height) for im in bench.images)
    return ", ".join(f"{w}x{h} ({n})" for (w, h), n in sizes.most_common())
