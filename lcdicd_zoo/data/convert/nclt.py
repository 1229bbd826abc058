"""``convert nclt``: NCLT sessions as a cross-session benchmark (LCD-only, or with imported changes).

Layout::

    SRC/<date>/lb3/Cam{1..5}/<utime>.tiff     images of one camera (utime: microseconds)
    SRC/groundtruth_<date>.csv                 poses, no header: utime, x, y, z, roll, pitch, yaw
                                               (also found under SRC/ground_truth/ or SRC/<date>/)

Every ``stride``-th image of ``camera`` (in time order) is used; its pose is the ground-truth row
nearest in time (within ``max_time_gap_s``, else the image is left out and counted). Images are
rotated (``rotate``: cw, the usual upright view, ccw or none) and written as PNG. Roles by session:
``map_sessions`` (default: the first date), ``query_sessions`` (default: every other date),
``train_sessions`` (default: none). The GT reference of a query is the map image nearest in x, y
within ``max_distance_m`` whose yaw differs by at most ``max_yaw_deg`` (queries without one are left
out and counted). Place = the map image's cell in a grid of ``max_distance_m`` squares (a query takes
its reference's), so the images next to the reference are not drawn as its distractors. A train
image's place is its own pose's cell by the same grid (a map cell's place, else a new one after the
map's), so train images of one cell in two sessions are one place: what ``place_net`` learns from.

Changes: with ``annotations`` (a COCO file, e.g. a CVAT or Label Studio export of the converted query
images) the queries it lists get its boxes / masks (matched by file stem: the converted name or the
utime) and the others are left out; without it the benchmark is LCD-only
(``info.changes_annotated: false``), which ``eval`` scores for LCD alone.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import cv2
import numpy as np

from lcdicd_zoo.data.convert.base import ConvertError, list_images, require_dir
from lcdicd_zoo.data.convert.builder import BenchmarkBuilder
from lcdicd_zoo.data.convert.coco_import import coco_annotations, coco_stems, read_coco
from lcdicd_zoo.data.convert.converter import Converter
from lcdicd_zoo.data.format_v1 import read_rgb
from lcdicd_zoo.markers import Max, Min, PositiveInt, Weight

Rotation = Literal["cw", "ccw", "none"]
ROTATIONS = {"cw": cv2.ROTATE_90_CLOCKWISE, "ccw": cv2.ROTATE_90_COUNTERCLOCKWISE, "none": None}
_DATE = re.compile(r"^\d{4}-\d{2}-\d{2}$")
_CHUNK = 2048  # queries per block of the nearest-reference distance matrix


@dataclass
class Frames:
    """The used images of one session: paths, utimes and poses (x, y, yaw in radians)."""

    session: str
    paths: list[Path]
    utime: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray


def find_groundtruth(src: Path, date: str) -> Path:
    name = f"groundtruth_{date}.csv"
    places = [src / name, src / "ground_truth" / name, src / date / name]
    for p in places:
        if p.is_file():
            return p
    raise ConvertError(f"{places[0]}: missing ground truth of {date} (nor in ground_truth/, {date}/)")


def read_groundtruth(path: Path) -> tuple[np.ndarray, int]:
    """Rows (utime, x, y, z, roll, pitch, yaw) sorted by utime, and how many rows with NaN were left out."""
    try:
        rows = np.genfromtxt(path, delimiter=",", dtype=np.float64, ndmin=2)
    except ValueError as exc:
        raise ConvertError(f"{path}: not a CSV of numbers ({exc})") from None
    if rows.ndim != 2 or rows.shape[1] != 7:
        raise ConvertError(f"{path}: expected 7 columns (utime, x, y, z, roll, pitch, yaw), got {rows.shape}")
    bad = np.isnan(rows).any(axis=1)
    rows = rows[~bad]
    if not rows.size:
        raise ConvertError(f"{path}: no pose rows without NaN")
    return rows[np.argsort(rows[:, 0], kind="stable")], int(bad.sum())


def wrap_deg(a: np.ndarray) -> np.ndarray:
    """Angles in degrees wrapped to [-180, 180)."""
    return (a + 180.0) % 360.0 - 180.0


def nearest_references(query: Frames, ref: Frames, max_distance_m: float, max_yaw_deg: float) -> np.ndarray:
    """Index into ``ref`` of each query's nearest image within the distance and yaw bounds (-1: none).

    Blocks of queries against all references: squared distances, out-of-bounds pairs set to inf, argmin.
    """
    out = np.full(query.x.size, -1, dtype=np.int64)
    for start in range(0, query.x.size, _CHUNK):
        sl = slice(start, start + _CHUNK)
        d2 = (query.x[sl, None] - ref.x[None]) ** 2 + (query.y[sl, None] - ref.y[None]) ** 2
        dyaw = np.abs(wrap_deg(np.degrees(query.yaw[sl, None] - ref.yaw[None])))
        d2[(d2 > max_distance_m**2) | (dyaw > max_yaw_deg)] = np.inf
        j = np.argmin(d2, axis=1)
        found = np.isfinite(d2[np.arange(j.size), j])
        out[sl] = np.where(found, j, -1)
    return out


class NCLTConverter(Converter):
    def __init__(
        self,
        camera: Annotated[int, Min(0), Max(5)] = 5,  # Cam0..Cam5
        stride: PositiveInt = 1,
        rotate: Rotation = "cw",
        map_sessions: Sequence[str] | None = None,
        query_sessions: Sequence[str] | None = None,
        train_sessions: Sequence[str] = (),
        max_distance_m: Weight = 5.0,
        max_yaw_deg: Weight = 30.0,
        max_time_gap_s: Weight = 0.1,
        annotations: str | None = None,
    ) -> None:
        if int(camera) not in range(6):
            raise ConvertError(f"converter.camera must be 0..5 (Cam0..Cam5), got {camera}")
        if int(stride) < 1:
            raise ConvertError(f"converter.stride must be >= 1, got {stride}")
        if rotate not in ROTATIONS:
            raise ConvertError(f"converter.rotate must be one of {list(ROTATIONS)}, got {rotate!r}")
        self.camera, self.stride, self.rotate = int(camera), int(stride), rotate
        self.map_sessions = None if map_sessions is None else [str(s) for s in map_sessions]
        self.query_sessions = None if query_sessions is None else [str(s) for s in query_sessions]
        self.train_sessions = [str(s) for s in train_sessions]
        self.max_distance_m, self.max_yaw_deg = float(max_distance_m), float(max_yaw_deg)
        self.max_time_gap_s = float(max_time_gap_s)
        self.annotations = annotations

    # -------------------------------------------------------------------------------------- sessions

    def sessions(self, src: Path) -> tuple[list[str], list[str], list[str]]:
        """(map, query, train) session dates, checked to exist and not to overlap."""
        dates = sorted(p.name for p in src.iterdir() if p.is_dir() and _DATE.match(p.name))
        if not dates:
            raise ConvertError(f"{src}: no session folders <YYYY-MM-DD>/lb3/ found")
        maps = self.map_sessions or dates[:1]
        queries = self.query_sessions or [d for d in dates if d not in maps and d not in self.train_sessions]
        roles = {"map_sessions": maps, "query_sessions": queries, "train_sessions": self.train_sessions}
        for key, names in roles.items():
            for d in names:
                if d not in dates:
                    raise ConvertError(f"{src / d}: session of converter.{key} not found (have {dates})")
        seen: dict[str, str] = {}
        for key, names in roles.items():
            for d in names:
                if d in seen:
                    raise ConvertError(f"session {d} is in both converter.{seen[d]} and converter.{key}")
                seen[d] = key
        if not queries:
            raise ConvertError(f"{src}: no query session (the map has {maps}); set converter.query_sessions")
        return maps, queries, list(self.train_sessions)

    def frames(self, src: Path, date: str, out: BenchmarkBuilder) -> Frames:
        cam = f"Cam{self.camera}"
        folder = require_dir(src / date / "lb3" / cam, f"camera {self.camera} of session {date}")
        files = list_images(folder, f"lb3/Cam{self.camera}/ of {date}", (".tiff", ".tif"))
        bad = [p for stem, p in files.items() if not stem.isdigit()]
        if bad:
            raise ConvertError(f"{bad[0]}: unknown file name (expected <utime>.tiff)")
        items = sorted((int(stem), p) for stem, p in files.items())[:: self.stride]
        gt_path = find_groundtruth(src, date)
        gt, n_nan = read_groundtruth(gt_path)
        out.notes[f"pose rows with NaN left out ({date})"] += n_nan
        t = np.array([u for u, _ in items], dtype=np.float64)
        pos = np.clip(np.searchsorted(gt[:, 0], t), 1, len(gt) - 1) if len(gt) > 1 else np.zeros(t.size, int)
        prev = np.clip(pos - 1, 0, len(gt) - 1)
        j = np.where(np.abs(gt[prev, 0] - t) <= np.abs(gt[pos, 0] - t), prev, pos)
        ok = np.abs(gt[j, 0] - t) <= self.max_time_gap_s * 1e6
        out.notes[f"images without a pose within {self.max_time_gap_s:g} s left out"] += int((~ok).sum())
        j = j[ok]
        paths = [p for (_, p), keep in zip(items, ok, strict=True) if keep]
        return Frames(date, paths, t[ok].astype(np.int64), gt[j, 1], gt[j, 2], gt[j, 6])

    # --------------------------------------------------------------------------------------- convert

    def _add(self, out: BenchmarkBuilder, path: Path, utime: int, date: str, role: str, place: int | None):
        name = f"{role}/{date}/Cam{self.camera}_{utime}"
        if ROTATIONS[self.rotate] is None:
            return out.add_image(path, f"{name}{path.suffix}", role, date, place)
        if out.images_mode == "link":
            raise ConvertError("convert.images=link cannot link rotated images: use copy or rotate=none")
        rgb = cv2.rotate(read_rgb(path, context="NCLT image"), ROTATIONS[self.rotate])
        return out.add_image(path, f"{name}.png", role, date, place, rgb=rgb)

    def convert(self, src: Path, out: BenchmarkBuilder) -> None:
        maps, queries, trains = self.sessions(src)
        map_frames = [self.frames(src, d, out) for d in maps]
        ref = Frames(
            "map",
            [p for f in map_frames for p in f.paths],
            *(np.concatenate([getattr(f, k) for f in map_frames]) for k in ("utime", "x", "y", "yaw")),
        )
        sessions = [f.session for f in map_frames for _ in f.paths]
        cells = np.stack([np.floor(ref.x / self.max_distance_m), np.floor(ref.y / self.max_distance_m)], 1)
        _, place = np.unique(cells, axis=0, return_inverse=True)
        coco = read_coco(Path(self.annotations)) if self.annotations else None
        stems = set(coco_stems(coco, Path(self.annotations)).values()) if coco else None

        picked = []  # (frames, index, reference index)
        for d in queries:
            q = self.frames(src, d, out)
            j = nearest_references(q, ref, self.max_distance_m, self.max_yaw_deg)
            bounds = f"{self.max_distance_m:g} m, {self.max_yaw_deg:g} deg"
            out.notes[f"query images with no map image within {bounds} left out"] += int((j < 0).sum())
            for i in np.flatnonzero(j >= 0).tolist():
                if stems is not None and not ({f"Cam{self.camera}_{q.utime[i]}", str(q.utime[i])} & stems):
                    out.notes["query images not in the annotation file left out"] += 1
                    continue
                picked.append((q, i, int(j[i])))

        map_recs = {}
        for k in range(len(ref.paths)):
            map_recs[k] = self._add(out, ref.paths[k], int(ref.utime[k]), sessions[k], "map", int(place[k]))
        by_stem = {}
        for q, i, k in picked:
            rec = self._add(out, q.paths[i], int(q.utime[i]), q.session, "query", int(place[k]))
            out.add_pair(rec, map_recs[k])
            by_stem[f"Cam{self.camera}_{q.utime[i]}"] = by_stem[str(q.utime[i])] = rec
        known = {(int(a), int(b)): int(k) for (a, b), k in zip(cells.tolist(), place.tolist(), strict=True)}
        for d in trains:
            t = self.frames(src, d, out)
            train_cells = np.stack(
                [np.floor(t.x / self.max_distance_m), np.floor(t.y / self.max_distance_m)], 1
            )
            for p, u, (a, b) in zip(t.paths, t.utime.tolist(), train_cells.astype(int).tolist(), strict=True):
                cell_place = known.setdefault((a, b), len(known))  # a cell no map image is in: a new place
                self._add(out, p, u, d, "train", cell_place)
        if coco is not None:
            self._import(coco, Path(self.annotations), by_stem, out)
        else:
            out.info["changes_annotated"] = False  # LCD-only: pairs, no annotations

    def _import(self, coco: dict, path: Path, by_stem: dict, out: BenchmarkBuilder) -> None:
        stems = coco_stems(coco, path)
        for iid, s in stems.items():
            if s not in by_stem:
                raise ConvertError(
                    f"{path}: images id={iid} ('{s}') is no converted query image (not of camera "
                    f"{self.camera} in the query sessions, or no map image within the bounds)"
                )
        recs = {iid: by_stem[s] for iid, s in stems.items()}
        sizes = {iid: (r.width, r.height) for iid, r in recs.items()}
        for a in coco_annotations(coco, path, sizes):
            out.add_annotation(
                recs[a["image_id"]],
                a["bbox"],
                a["change"],
                a["category"],
                area=a["area"],
                segmentation=a["segmentation"],
                iscrowd=a["iscrowd"],
            )
            out.notes["annotations imported"] += 1
