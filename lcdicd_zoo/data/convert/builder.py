"""Collects a converted dataset's images, pairs and changes; writes them as a validated format-v1 folder."""

from __future__ import annotations

import os
import shutil
from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from lcdicd_zoo.data.convert.base import ConvertError
from lcdicd_zoo.data.format_v1 import (
    CHANGE_KINDS,
    ROLES,
    Annotation,
    Benchmark,
    Category,
    ImageRecord,
    Pair,
    TrainPair,
    load_benchmark,
    make_benchmark,
    read_rgb,
    write_annotations,
    write_image,
)
from lcdicd_zoo.data.masks import components, label_rles

IMAGE_MODES = ("copy", "link")
SEGMENTATION_MODES = ("rle", "none")


class BenchmarkBuilder:
    """A format-v1 folder under construction at ``root`` (which must not exist yet).

    - ``images``: ``copy`` the dataset's image files or ``link`` them (symbolic links to the absolute
      source paths); images a converter had to transform (e.g. rotate) are written as PNG either way.
    - Change maps become annotations by connected components (``connectivity``, 8 by default) of each
      change label; components under ``min_area_px`` pixels are dropped and counted in the notes. Each
      kept component's box is its tight pixel box, its ``area`` its pixel count, and with
      ``segmentation=rle`` its mask is kept as a COCO compressed RLE.
    - Train pairs (format 1.3, :meth:`add_train_pair`): two aligned train images and the change map
      of the pair, annotated by the same component rule (their counts noted apart, ``train pairs: ...``).
    - ``notes`` counts what the conversion met (pairs, dropped components, ...) for the summary;
      ``left_out`` lists, by reason, the source files a converter chose to leave out (:meth:`leave_out`,
      counted in ``notes`` too); ``remarks`` are lines for the summary (a detected layout).
    """

    def __init__(
        self,
        root: Path,
        *,
        images: str = "copy",
        min_area_px: int = 1,
        connectivity: int = 8,
        segmentation: str = "rle",
    ) -> None:
        if images not in IMAGE_MODES:
            raise ConvertError(f"convert.images must be one of {IMAGE_MODES}, got {images!r}")
        if segmentation not in SEGMENTATION_MODES:
            raise ConvertError(
                f"convert.segmentation must be one of {SEGMENTATION_MODES}, got {segmentation!r}"
            )
        if int(min_area_px) < 1:
            raise ConvertError(f"convert.min_area_px must be >= 1, got {min_area_px}")
        if connectivity not in (4, 8):
            raise ConvertError(f"convert.connectivity must be 4 or 8, got {connectivity}")
        self.root = Path(root)
        self.images_mode, self.segmentation = images, segmentation
        self.min_area_px, self.connectivity = int(min_area_px), int(connectivity)
        self.images: list[ImageRecord] = []
        self.pairs: list[Pair] = []
        self.annotations: list[Annotation] = []
        self.train_pairs: list[TrainPair] = []
        self._train_changes = 0  # train-pair change ids: their own numbering, 1..n
        self.categories: dict[str, int] = {}
        self.notes: Counter[str] = Counter()
        self.info: dict[str, Any] = {}  # keys a converter adds to info (e.g. changes_annotated)
        self.remarks: list[str] = []  # lines for the summary (e.g. the layout a converter detected)
        self.left_out: dict[str, list[str]] = {}  # reason -> the source files left out for it
        self._names: set[str] = set()
        self._sources: dict[int, Path] = {}

    # ------------------------------------------------------------------------------------------ images

    def add_image(
        self,
        src: Path,
        name: str,
        role: str,
        session: str,
        place: int | None,
        *,
        rgb: np.ndarray | None = None,
    ) -> ImageRecord:
        """Add one image as ``name`` (its path in the folder): the file ``src`` copied or linked, or
        ``rgb`` (uint8 (H, W, 3), a transformed ``src``) written as PNG. Returns its record."""
        if role not in ROLES:
            raise ValueError(f"unknown role {role!r}")
        if name in self._names:
            raise ConvertError(f"{src}: two images would be written as {name!r}")
        dst = self.root / name
        if rgb is None:
            rgb = read_rgb(src, context="source image")
            dst.parent.mkdir(parents=True, exist_ok=True)
            if self.images_mode == "link":
                os.symlink(src.resolve(), dst)
            else:
                shutil.copyfile(src, dst)
        else:
            if Path(name).suffix.lower() != ".png":
                raise ValueError(f"a written image must be a .png, got {name!r}")
            write_image(dst, rgb)
        h, w = rgb.shape[:2]
        rec = ImageRecord(len(self.images) + 1, name, int(w), int(h), session, place, role)
        self.images.append(rec)
        self._names.add(name)
        self._sources[rec.id] = src
        self.notes[f"images: {role}"] += 1
        return rec

    def add_pair(self, query: ImageRecord, reference: ImageRecord, *, aligned: bool = False) -> None:
        """``reference`` is the GT reference of ``query``; ``aligned``: the two are pixel-aligned (a
        change-detection pair) and must have one size."""
        if aligned and (query.width, query.height) != (reference.width, reference.height):
            raise ConvertError(
                f"{self._sources[query.id]}: size mismatch: {query.width}x{query.height}, its reference "
                f"{self._sources[reference.id]} is {reference.width}x{reference.height}"
            )
        self.pairs.append(Pair(query.id, reference.id))
        self.notes["pairs"] += 1

    def leave_out(self, reason: str, src: Path) -> None:
        """Record that ``src`` (one item of the dataset) is not converted, for ``reason``: counted in
        ``notes`` under the reason and listed in ``left_out``, so the summary shows it."""
        self.left_out.setdefault(reason, []).append(str(src))
        self.notes[reason] += 1

    # ----------------------------------------------------------------------------------------- changes

    def category_id(self, name: str) -> int:
        if name not in self.categories:
            self.categories[name] = len(self.categories) + 1
        return self.categories[name]

    def add_annotation(
        self,
        query: ImageRecord,
        bbox: tuple[float, float, float, float],
        change: str,
        category: str,
        *,
        area: float | None = None,
        segmentation: Any = None,
        iscrowd: int = 0,
    ) -> Annotation:
        """One changed object of ``query`` (COCO ``[x, y, w, h]`` box, query pixels)."""
        if change not in CHANGE_KINDS:
            raise ValueError(f"unknown change kind {change!r}")
        ann = Annotation(
            len(self.annotations) + 1,
            query.id,
            self.category_id(category),
            tuple(float(v) for v in bbox),
            float(bbox[2] * bbox[3] if area is None else area),
            change,
            int(iscrowd),
            segmentation,
        )
        self.annotations.append(ann)
        return ann

    def add_changes(
        self,
        query: ImageRecord,
        labels: np.ndarray,
        classes: Mapping[int, tuple[str, str]],
        source: Path,
    ) -> int:
        """Annotate ``query`` from its change map: ``labels`` (H, W) ints, 0 = unchanged, every other
        value ``v`` a change of kind and category ``classes[v]``. One annotation per connected
        component of each value (the dataset's classes stay apart). Returns the number kept."""
        if labels.shape != (query.height, query.width):
            raise ConvertError(
                f"{source}: size mismatch: the mask is {labels.shape[1]}x{labels.shape[0]}, its image "
                f"{self._sources[query.id]} is {query.width}x{query.height}"
            )
        found = self._components(labels, classes, source, "")
        for bbox, change, category, area, rle in found:
            self.add_annotation(query, bbox, change, category, area=area, segmentation=rle)
        self.notes["annotations"] += len(found)
        return len(found)

    def _components(
        self, labels: np.ndarray, classes: Mapping[int, tuple[str, str]], source: Path, prefix: str
    ) -> list[tuple[tuple[int, int, int, int], str, str, int, Any]]:
        """(box, kind, category, pixel area, RLE or None) of each kept component of each change value,
        counting what it found and dropped in ``notes`` (keys after ``prefix``)."""
        values = [int(v) for v in np.unique(labels) if v != 0]
        unknown = [v for v in values if v not in classes]
        if unknown:
            raise ConvertError(f"{source}: mask value(s) {unknown[:8]} mean no known change class")
        found = []
        for v in values:
            change, category = classes[v]
            n, comp, stats = components(labels == v, self.connectivity)
            area = stats[:, 4]
            keep = np.flatnonzero(area >= self.min_area_px) + 1  # component labels
            self.notes[f"{prefix}change components found"] += n
            self.notes[f"{prefix}components under min_area_px={self.min_area_px} dropped"] += n - keep.size
            dropped_px = int(area[area < self.min_area_px].sum())
            self.notes[f"{prefix}changed pixels in dropped components"] += dropped_px
            rles = label_rles(comp, keep.tolist()) if self.segmentation == "rle" and keep.size else {}
            for k in keep.tolist():
                x, y, w, h, a = (int(s) for s in stats[k - 1])
                found.append(((x, y, w, h), change, category, a, rles.get(k)))
        return found

    def add_train_pair(
        self,
        query: ImageRecord,
        reference: ImageRecord,
        labels: np.ndarray,
        classes: Mapping[int, tuple[str, str]],
        source: Path,
    ) -> TrainPair:
        """Two train images and the pair's change map (``labels`` in ``query``'s pixels, as in
        :meth:`add_changes`) as a train pair (1.3); the images must have one size."""
        for rec in (query, reference):
            if rec.role != "train":
                raise ValueError(f"a train pair joins train images, got image {rec.id} of role {rec.role!r}")
        if (query.width, query.height) != (reference.width, reference.height):
            raise ConvertError(
                f"{self._sources[query.id]}: size mismatch: {query.width}x{query.height}, its reference "
                f"{self._sources[reference.id]} is {reference.width}x{reference.height}"
            )
        if labels.shape != (query.height, query.width):
            raise ConvertError(
                f"{source}: size mismatch: the mask is {labels.shape[1]}x{labels.shape[0]}, its image "
                f"{self._sources[query.id]} is {query.width}x{query.height}"
            )
        changes = []
        for bbox, change, category, area, rle in self._components(labels, classes, source, "train pairs: "):
            self._train_changes += 1
            box = tuple(float(v) for v in bbox)
            cid = self.category_id(category)
            changes.append(Annotation(self._train_changes, query.id, cid, box, float(area), change, 0, rle))
        pair = TrainPair(len(self.train_pairs) + 1, query.id, reference.id, tuple(changes))
        self.train_pairs.append(pair)
        self.notes["train pairs"] += 1
        self.notes["train pairs: annotations"] += len(changes)
        return pair

    # ------------------------------------------------------------------------------------------ finish

    def finish(self, info: Mapping[str, Any]) -> Benchmark:
        """Write ``annotations.json`` (validated) and read the folder back, decoding every image."""
        if not self.pairs:
            raise ConvertError(f"no query / reference pairs found: nothing to convert (output {self.root})")
        categories = [Category(i, n) for n, i in self.categories.items()]
        info = {**dict(info), **self.info}
        bench = make_benchmark(
            self.root, info, self.images, categories, self.annotations, self.pairs, self.train_pairs
        )
        write_annotations(bench, self.root)
        return load_benchmark(self.root)
