"""Generate the embedded procedural cross-season benchmark as a format-v1 folder.

Places: ``route`` places hold the queries and their GT references, ``distractor`` places only add
map images (no annotations), ``train`` places are the independent set for the generic AE. Each
route place gets ``queries_per_place`` of the 12 ordered (query season, reference season) pairings,
cycling through them so that every pairing is used equally often (within one) across places.

Annotation rule (documented in ``info.annotation_rule``): for a query (place p, session q) and its GT
reference (p, r), every slot whose object differs between r and q is one change, in query-image
pixels: ``appeared`` (only in q; the box of its visible pixels in the query), ``disappeared`` (only in
r; the reference's visible object mask warped by the *query's* homography) or ``replaced`` (a
different object; the union of both). Boxes are clipped to the image; ``area`` = w * h. A change is
dropped (not annotated, counted in ``info.dropped_small_changes``) only when its pixels in the query
cover less than ``objects.min_visible_area_frac`` of the image, or its box is narrower or lower than
``objects.min_visible_side_px``. Nothing else is dropped.

Train images (format 1.2) carry every visible object's box with ``change: null``, for proposal
training: the box of the object's visible pixels in that image (the occlusion-aware label map warped
by the image's own homography, clipped to the image), kept under the same size rule as a change
(``min_visible_area_frac`` of the image, ``min_visible_side_px`` per side); a fully occluded or
out-of-view object has no pixels and no box. They come from the label maps the images are rendered
with, drawing no random number, so no pixel and no query annotation changes; their ids follow the
queries' annotations.

Train pairs (format 1.3): each train place gets ``train_pairs_per_place`` of its sessions' ordered
(query, reference) pairings (all n * (n - 1) by default), in the order of ``PAIRINGS`` restricted to
its sessions, starting at offset ``place index * k`` as for route places; each pair's changes follow
the query annotation rule above (the train query's camera, the same size rule; their drops counted in
``info.dropped_small_train_changes``). They too come from the rendered label maps and draw no random
number, so every image, every annotation record and ``info.dropped_small_changes`` are those of a
benchmark without train pairs; they are written after everything else (the ``train_pairs`` section).
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from lcdicd_zoo.data.format_v1 import (
    Annotation,
    Benchmark,
    Category,
    ImageRecord,
    Pair,
    TrainPair,
    load_benchmark,
    make_benchmark,
    write_annotations,
    write_image,
)
from lcdicd_zoo.data.synthetic.assets import make_assets
from lcdicd_zoo.data.synthetic.camera import warp_labels
from lcdicd_zoo.data.synthetic.config import (
    CATEGORIES,
    GENERATOR_VERSION,
    SESSIONS,
    SyntheticConfig,
    preset_name,
)
from lcdicd_zoo.data.synthetic.layout import sample_layout
from lcdicd_zoo.data.synthetic.objects import CATEGORY_IDS, ObjectSpec
from lcdicd_zoo.data.synthetic.render import Canvas, finish_view, render_canvas, view_homography
from lcdicd_zoo.data.synthetic.world import make_world

# The 12 ordered (query, reference) season pairings. Consecutive entries have different query seasons,
# so a place's few queries are different photographs.
PAIRINGS: tuple[tuple[str, str], ...] = tuple(
    (SESSIONS[q], SESSIONS[(q + k) % 4]) for k in (1, 2, 3) for q in range(4)
)
ANNOTATION_RULE = (
    "For a query (place p, session q) and its GT reference (p, r), each slot whose object differs is one "
    "change in query pixels: appeared (object only in q: box of its visible pixels in the query), "
    "disappeared (only in r: the reference's visible object mask warped by the query's homography), "
    "replaced (different objects: union of both boxes; category = the query's object). Boxes are clipped "
    "to the image and area = w*h. A change is dropped, and counted in dropped_small_changes, only if its "
    "pixels in the query cover less than min_visible_area_frac of the image or its box is narrower or "
    "lower than min_visible_side_px. Train images carry every visible object's box (change null): the "
    "box of its visible pixels in that image, kept under the same size rule. Train pairs (two sessions of a "
    "train place) carry their changes by the query rule, in the train query's pixels."
)


@dataclass(frozen=True)
class PlacePlan:
    place: int
    kind: str  # "route", "distractor", "train"
    sessions: tuple[str, ...]  # the sessions rendered (one image each)
    queries: tuple[tuple[str, str], ...] = ()  # (query session, reference session), route places only
    train_pairs: tuple[tuple[str, str], ...] = ()  # (query session, reference session), train places only


@dataclass(frozen=True)
class Change:
    slot: int
    category: str
    change: str
    bbox: tuple[float, float, float, float]
    visible_px: int


@dataclass
class PlaceResult:
    plan: PlacePlan
    files: dict[str, str]  # session -> file name
    changes: dict[tuple[str, str], list[Change]] = field(default_factory=dict)
    changed_frac: dict[tuple[str, str], float] = field(default_factory=dict)
    dropped: int = 0
    objects: dict[str, list[Change]] = field(default_factory=dict)  # train places: session -> visible objects
    train_changes: dict[tuple[str, str], list[Change]] = field(default_factory=dict)  # train places' pairs
    train_dropped: int = 0


def plan_places(cfg: SyntheticConfig) -> list[PlacePlan]:
    """Every place with its kind and sessions; place ids: route, then distractor, then train."""
    plans: list[PlacePlan] = []
    k = cfg.queries_per_place
    for i in range(cfg.n_route_places):
        queries = tuple(PAIRINGS[(i * k + j) % len(PAIRINGS)] for j in range(k))
        used = {s for qr in queries for s in qr}
        plans.append(PlacePlan(i, "route", tuple(s for s in SESSIONS if s in used), queries))
    base = cfg.n_route_places
    for d in range(cfg.n_distractor_places):
        ss = {SESSIONS[(d + j) % 4] for j in range(cfg.distractor_sessions_per_place)}
        plans.append(PlacePlan(base + d, "distractor", tuple(s for s in SESSIONS if s in ss)))
    base += cfg.n_distractor_places
    for t in range(cfg.n_train_places):
        ss = {SESSIONS[(t + j) % 4] for j in range(cfg.train_sessions_per_place)}
        own = [qr for qr in PAIRINGS if qr[0] in ss and qr[1] in ss]  # ordered pairings of its sessions
        n = min(cfg.train_pairs_per_place, len(own))
        train_pairs = tuple(own[(t * n + j) % len(own)] for j in range(n))
        plans.append(PlacePlan(base + t, "train", tuple(s for s in SESSIONS if s in ss), (), train_pairs))
    return plans


def file_name(plan: PlacePlan, session: str) -> str:
    return f"images/{plan.kind}/p{plan.place:05d}_{session}.png"


def _bbox(mask: np.ndarray) -> tuple[int, int, int, int] | None:
    rows, cols = np.flatnonzero(mask.any(1)), np.flatnonzero(mask.any(0))
    if rows.size == 0:
        return None
    return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1


def compute_changes(
    query_objects: dict[int, ObjectSpec],
    query_labels: np.ndarray,
    ref_objects: dict[int, ObjectSpec],
    ref_labels_in_query: np.ndarray,
    min_area_px: float,
    min_side_px: int,
) -> tuple[list[Change], int, np.ndarray]:
    """The annotated changes of one query, the number dropped by the size rule, and their union mask."""
    changes: list[Change] = []
    dropped = 0
    union = np.zeros(query_labels.shape, bool)
    for slot in sorted(set(query_objects) | set(ref_objects)):
        a, b = query_objects.get(slot), ref_objects.get(slot)
        if a is not None and b is not None and a.uid == b.uid:
            continue  # the same object in both sessions: no change
        if a is not None and b is not None:
            kind, cat = "replaced", a.category
            mask = (query_labels == slot) | (ref_labels_in_query == slot)
        elif a is not None:
            kind, cat = "appeared", a.category
            mask = query_labels == slot
        else:
            assert b is not None
            kind, cat = "disappeared", b.category
            mask = ref_labels_in_query == slot
        box = _bbox(mask)
        n = int(mask.sum())
        if box is None or n < min_area_px or box[2] - box[0] < min_side_px or box[3] - box[1] < min_side_px:
            dropped += 1
            continue
        x0, y0, x1, y1 = box
        changes.append(Change(slot, cat, kind, (float(x0), float(y0), float(x1 - x0), float(y1 - y0)), n))
        union |= mask
    return changes, dropped, union


def visible_objects(
    objects: dict[int, ObjectSpec], labels: np.ndarray, min_area_px: float, min_side_px: int
) -> list[Change]:
    """Each object's box of visible pixels in one image (``labels``: its warped label map), by slot,
    under the change size rule; ``Change.change`` is empty (an object, not a change)."""
    found: list[Change] = []
    for slot in sorted(objects):
        mask = labels == slot
        box = _bbox(mask)
        n = int(mask.sum())
        if box is None or n < min_area_px or box[2] - box[0] < min_side_px or box[3] - box[1] < min_side_px:
            continue
        x0, y0, x1, y1 = box
        bbox = (float(x0), float(y0), float(x1 - x0), float(y1 - y0))
        found.append(Change(slot, objects[slot].category, "", bbox, n))
    return found


def render_place(cfg: SyntheticConfig, plan: PlacePlan, out_dir: Path | None) -> PlaceResult:
    """Render (and, with ``out_dir``, write) all images of one place and annotate its queries."""
    world = make_world(cfg)
    layout = sample_layout(world, plan.place)
    assets = make_assets(world, layout)
    canvases: dict[str, Canvas] = {}
    homs: dict[str, np.ndarray] = {}
    files: dict[str, str] = {}
    for s in plan.sessions:
        canvases[s] = render_canvas(world, layout, assets, s)
        homs[s] = view_homography(world, plan.place, s)
        files[s] = file_name(plan, s)
        if out_dir is not None:
            write_image(out_dir / files[s], finish_view(world, canvases[s], homs[s], plan.place, s))
    result = PlaceResult(plan, files)
    size = (world.w, world.h)
    min_area = cfg.objects.min_visible_area_frac * world.w * world.h
    for q, r in plan.queries:
        q_lab = warp_labels(canvases[q].labels, homs[q], size)
        r_lab = warp_labels(canvases[r].labels, homs[q], size)  # the reference seen by the query's camera
        ch, dropped, union = compute_changes(
            canvases[q].objects, q_lab, canvases[r].objects, r_lab, min_area, cfg.objects.min_visible_side_px
        )
        result.changes[(q, r)] = ch
        result.changed_frac[(q, r)] = float(union.mean())
        result.dropped += dropped
    for q, r in plan.train_pairs:  # the query rule on a train place's pairings; no random number drawn
        q_lab = warp_labels(canvases[q].labels, homs[q], size)
        r_lab = warp_labels(canvases[r].labels, homs[q], size)
        ch, dropped, _ = compute_changes(
            canvases[q].objects, q_lab, canvases[r].objects, r_lab, min_area, cfg.objects.min_visible_side_px
        )
        result.train_changes[(q, r)] = ch
        result.train_dropped += dropped
    if plan.kind == "train":  # deterministic from the rendered label maps: no random number drawn
        for s in plan.sessions:
            labels = warp_labels(canvases[s].labels, homs[s], size)
            result.objects[s] = visible_objects(
                canvases[s].objects, labels, min_area, cfg.objects.min_visible_side_px
            )
    return result


def _worker_init() -> None:
    cv2.setNumThreads(1)  # two processes on two cores; OpenCV's own threads would only compete


def _job(args: tuple[dict, PlacePlan, str]) -> PlaceResult:
    cfg_dict, plan, out = args
    return render_place(SyntheticConfig.from_dict(cfg_dict), plan, Path(out))


def _results(
    cfg: SyntheticConfig, plans: list[PlacePlan], out_dir: Path, workers: int
) -> Iterator[PlaceResult]:
    if workers <= 1:
        old = cv2.getNumThreads()
        cv2.setNumThreads(1)  # the same setting as in the workers
        try:
            for plan in plans:
                yield render_place(cfg, plan, out_dir)
        finally:
            cv2.setNumThreads(old)
        return
    # spawn, not fork: the caller may hold torch / OpenCV thread pools that do not survive a fork.
    # An executor (not multiprocessing.Pool) so that a worker that dies raises instead of hanging.
    jobs = [(cfg.to_dict(), plan, str(out_dir)) for plan in plans]
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_worker_init) as ex:
        yield from ex.map(_job, jobs, chunksize=4)


def generate_benchmark(
    cfg: SyntheticConfig, out_dir: Path, progress: bool = False, *, workers: int = 1
) -> Benchmark:
    """Generate the benchmark into ``out_dir`` (images + ``annotations.json``) and return it loaded.

    The output depends only on ``cfg``: byte-identical across runs and for any ``workers``.
    ``workers`` > 1 renders places in that many spawned processes; as with any spawn-based
    multiprocessing, a calling script then needs the ``if __name__ == "__main__":`` guard (its top level
    is re-imported in each worker), which is why the default is one process.
    """
    cfg.validate()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    plans = plan_places(cfg)
    it = _results(cfg, plans, out_dir, max(int(workers), 1))
    if progress:
        from tqdm import tqdm

        it = tqdm(it, total=len(plans), desc="synthetic benchmark", unit="place")
    results = list(it)
    return _assemble(cfg, results, out_dir)


def _assemble(cfg: SyntheticConfig, results: list[PlaceResult], out_dir: Path) -> Benchmark:
    w, h = cfg.image_width, cfg.image_height
    images: list[ImageRecord] = []
    next_id = 1

    def add(place: int, session: str, fname: str, role: str) -> int:
        nonlocal next_id
        images.append(ImageRecord(next_id, fname, w, h, session, place, role))
        next_id += 1
        return next_id - 1

    for res in results:
        if res.plan.kind == "train":
            for s in res.plan.sessions:
                add(res.plan.place, s, res.files[s], "train")
    train_id: dict[tuple[int, str], int] = {(im.place, im.session): im.id for im in images}
    ref_id: dict[tuple[int, str], int] = {}
    for res in results:
        if res.plan.kind == "route":
            for s in sorted({r for _, r in res.plan.queries}, key=SESSIONS.index):
                ref_id[(res.plan.place, s)] = add(res.plan.place, s, res.files[s], "map")
    for res in results:
        if res.plan.kind == "distractor":
            for s in res.plan.sessions:
                add(res.plan.place, s, res.files[s], "map")
    annotations: list[Annotation] = []
    pairs: list[Pair] = []
    dropped = 0
    changed_frac: list[float] = []
    for res in results:
        if res.plan.kind != "route":
            continue
        dropped += res.dropped
        for q, r in res.plan.queries:
            qid = add(res.plan.place, q, res.files[q], "query")
            pairs.append(Pair(qid, ref_id[(res.plan.place, r)]))
            changed_frac.append(res.changed_frac[(q, r)])
            for ch in res.changes[(q, r)]:
                annotations.append(
                    Annotation(
                        id=len(annotations) + 1,
                        image_id=qid,
                        category_id=CATEGORY_IDS[ch.category],
                        bbox=ch.bbox,
                        area=float(ch.bbox[2] * ch.bbox[3]),
                        change=ch.change,
                    )
                )
    train_boxes = 0
    for res in results:  # after every query annotation, so the queries' annotation ids stay as they were
        for s in res.plan.sessions if res.plan.kind == "train" else ():
            for ob in res.objects[s]:
                annotations.append(
                    Annotation(
                        id=len(annotations) + 1,
                        image_id=train_id[(res.plan.place, s)],
                        category_id=CATEGORY_IDS[ob.category],
                        bbox=ob.bbox,
                        area=float(ob.bbox[2] * ob.bbox[3]),
                        change=None,
                    )
                )
                train_boxes += 1
    train_pairs: list[TrainPair] = []
    n_train_changes = train_dropped = 0
    for res in results:  # a section of their own: no image or annotation record above moves
        train_dropped += res.train_dropped
        for q, r in res.plan.train_pairs:
            qid, rid = train_id[(res.plan.place, q)], train_id[(res.plan.place, r)]
            changes = []
            for ch in res.train_changes[(q, r)]:
                n_train_changes += 1
                changes.append(
                    Annotation(
                        id=n_train_changes,
                        image_id=qid,
                        category_id=CATEGORY_IDS[ch.category],
                        bbox=ch.bbox,
                        area=float(ch.bbox[2] * ch.bbox[3]),
                        change=ch.change,
                    )
                )
            train_pairs.append(TrainPair(len(train_pairs) + 1, qid, rid, tuple(changes)))
    categories = [Category(CATEGORY_IDS[c], c) for c in CATEGORIES]
    preset = preset_name(cfg)
    info = {
        "name": f"synthetic-{preset}",
        "description": (
            "Procedural cross-season street benchmark (lcdicd_zoo): street-like places seen in four "
            "seasons (WI, SP, SU, AU) with per-view camera jitter; changed objects (car, pedestrian, "
            "construction_machine, poster, table, whiteboard) annotated in query coordinates relative to "
            "each query's GT reference (same place, other season). A stand-in for the NCLT cross-season "
            "setting of Tanaka et al., 'Simultaneous Detection of Loop-Closures and Changed Objects'."
        ),
        "generator": "lcdicd_zoo.data.synthetic",
        "generator_version": GENERATOR_VERSION,
        "config_hash": cfg.config_hash(),
        "preset": preset,
        "config": cfg.to_dict(),
        "annotation_rule": ANNOTATION_RULE,
        "dropped_small_changes": dropped,
        "train_object_boxes": train_boxes,
        "n_train_pairs": len(train_pairs),
        "dropped_small_train_changes": train_dropped,
        "mean_changed_area_frac": float(np.mean(changed_frac)) if changed_frac else 0.0,
        "pairings": [f"{q}->{r}" for q, r in PAIRINGS],
    }
    bench = make_benchmark(out_dir, info, images, categories, annotations, pairs, train_pairs)
    write_annotations(bench, out_dir)
    return load_benchmark(out_dir, check_images=False)
