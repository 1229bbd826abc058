"""Benchmark format v1: a folder with ``annotations.json`` (COCO detection plus a few keys) and images.

See the README section "Benchmark format v1". Readers validate everything and raise
:class:`FormatError` naming the file, the record and the field; nothing is skipped silently.

Versions: ``1.1`` adds the change kind ``changed``, an optional COCO ``segmentation`` per annotation
(:mod:`.masks`) and ``info.changes_annotated`` (false: an LCD-only benchmark, pairs and no
annotations). ``1.2`` adds object boxes on ``train`` images (``change: null``: an object, not a
change; what a proposal network learns from). ``1.3`` adds ``train_pairs``: pairs of train images
with their changes (what a change detector learns from; :class:`TrainPair`). Versions ``1``, ``1.1``
and ``1.2`` folders still read. A writer labels a file with the lowest version that holds its
content (``1`` when it uses none of the additions), so older readers still read it.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from lcdicd_zoo.data.masks import SegmentationError, changes_mask, segmentation_mask
from lcdicd_zoo.errors import UserError

FORMAT_VERSION = "1.3"  # the newest version this package reads and writes
READABLE_VERSIONS = ("1", "1.0", "1.1", "1.2", "1.3")
ANNOTATIONS_FILE = "annotations.json"
ROLES = ("train", "map", "query")
CHANGE_KINDS_1_0 = ("appeared", "disappeared", "replaced")
CHANGE_KINDS = (*CHANGE_KINDS_1_0, "changed")  # `changed`: a change of unknown kind (1.1)
# A box may stick out of its image by up to this many pixels (rounding of warped corners); readers clip it.
CLIP_TOLERANCE_PX = 1.0
# The largest image side the reader accepts (ints beyond it are a broken file, not a picture).
MAX_SIDE_PX = 2**31 - 1


class FormatError(UserError, ValueError):
    """A benchmark folder or record that does not follow format v1."""


@dataclass(frozen=True)
class ImageRecord:
    """One image of a benchmark. ``place`` is the viewpoint id (None where unknown)."""

    id: int
    file_name: str
    width: int
    height: int
    session: str
    place: int | None
    role: str


@dataclass(frozen=True)
class Category:
    id: int
    name: str


@dataclass(frozen=True)
class Annotation:
    """A changed object in a query image, or (``change`` None, 1.2) an object in a train image.
    ``bbox`` is COCO ``[x, y, w, h]`` in the image's pixels, clipped."""

    id: int
    image_id: int
    category_id: int
    bbox: tuple[float, float, float, float]
    area: float
    change: str | None  # None: a train image's object box (no change: train images have no reference)
    iscrowd: int = 0
    #: COCO RLE dict or polygon list (1.1), in query pixels; None: the box is the region
    segmentation: Any = field(default=None, hash=False)

    @property
    def xyxy(self) -> tuple[float, float, float, float]:
        x, y, w, h = self.bbox
        return (x, y, x + w, y + h)


@dataclass(frozen=True)
class Pair:
    """The GT reference (closest viewpoint, a ``map`` image) of a ``query`` image."""

    query_id: int
    reference_id: int


@dataclass(frozen=True)
class TrainPair:
    """Two ``train`` images of one size (1.3; views of one scene, pixel-aligned in the converted
    datasets, up to camera jitter in the synthetic ones) and every change of ``query_id`` relative to
    ``reference_id``, in the train query's pixels: the supervision a change detector learns from.

    ``changes`` are :class:`Annotation` records with ``image_id`` = ``query_id`` and a change kind,
    under the rules of a query's annotations (box, area, optional ``segmentation``); no change at all
    is a valid pair (a pair without change). Their ``id`` is unique among all train pairs' changes.
    """

    id: int
    query_id: int
    reference_id: int
    changes: tuple[Annotation, ...] = ()


@dataclass(eq=False)
class Benchmark:
    """A loaded, validated benchmark. Equality compares content (info and records), not ``root``."""

    root: Path
    info: dict[str, Any]
    images: list[ImageRecord]
    categories: list[Category]
    annotations: list[Annotation]
    pairs: list[Pair]
    #: pairs of train images with their changes (1.3); empty where the benchmark has none
    train_pairs: list[TrainPair] = field(default_factory=list)
    #: hash of annotations.json and every image file (set by :func:`lcdicd_zoo.data.content.content_digest`)
    digest: str | None = field(default=None, init=False, repr=False)
    _by_id: dict[int, ImageRecord] = field(init=False, repr=False)
    _ann_by_image: dict[int, list[Annotation]] = field(init=False, repr=False)
    _ref_of: dict[int, int] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.root = Path(self.root)
        self._by_id = {im.id: im for im in self.images}
        self._ann_by_image = {}
        for ann in self.annotations:
            self._ann_by_image.setdefault(ann.image_id, []).append(ann)
        self._ref_of = {p.query_id: p.reference_id for p in self.pairs}

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Benchmark):
            return NotImplemented
        return (
            self.info == other.info
            and self.images == other.images
            and self.categories == other.categories
            and self.annotations == other.annotations
            and self.pairs == other.pairs
            and self.train_pairs == other.train_pairs
        )

    def image(self, image_id: int) -> ImageRecord:
        return self._by_id[image_id]

    def by_role(self, role: str) -> list[ImageRecord]:
        if role not in ROLES:
            raise ValueError(f"unknown role {role!r}; expected one of {ROLES}")
        return [im for im in self.images if im.role == role]

    def annotations_of(self, image_id: int) -> list[Annotation]:
        return list(self._ann_by_image.get(image_id, []))

    @property
    def change_annotations(self) -> list[Annotation]:
        """The annotated changes (query images' annotations), without the train images' object boxes."""
        return [a for a in self.annotations if a.change is not None]

    @property
    def object_annotations(self) -> list[Annotation]:
        """The train images' object boxes (``change`` None, 1.2): what a proposal network trains on."""
        return [a for a in self.annotations if a.change is None]

    def reference_of(self, query_id: int) -> int:
        return self._ref_of[query_id]

    def train_pair_mask(self, pair: TrainPair) -> np.ndarray:
        """Bool (H, W) change mask of a train pair in its query's pixels: the union of its changes'
        regions (segmentation where given, else the box's pixels), the rule of a query's ground truth."""
        rec = self.image(pair.query_id)
        return changes_mask(pair.changes, rec.height, rec.width)

    @property
    def changes_annotated(self) -> bool:
        """False for an LCD-only benchmark (``info.changes_annotated: false``: pairs, no annotations)."""
        return self.info.get("changes_annotated", True) is not False

    def category_name(self, category_id: int) -> str:
        for c in self.categories:
            if c.id == category_id:
                return c.name
        raise KeyError(category_id)

    def path_of(self, image: ImageRecord | int) -> Path:
        rec = self.image(image) if isinstance(image, int) else image
        return self.root / rec.file_name

    def load_image(self, image: ImageRecord | int) -> np.ndarray:
        """The image as an RGB ``uint8`` array of shape (H, W, 3)."""
        rec = self.image(image) if isinstance(image, int) else image
        return read_rgb(self.path_of(rec), context=f"image id={rec.id}")

    def to_json(self) -> dict[str, Any]:
        return {
            "info": dict(self.info),
            "images": [
                {
                    "id": im.id,
                    "file_name": im.file_name,
                    "width": im.width,
                    "height": im.height,
                    "session": im.session,
                    "place": im.place,
                    "role": im.role,
                }
                for im in self.images
            ],
            "categories": [{"id": c.id, "name": c.name} for c in self.categories],
            "annotations": [_annotation_json(a) for a in self.annotations],
            "pairs": [{"query_id": p.query_id, "reference_id": p.reference_id} for p in self.pairs],
            # written only when there are some, so a file without them is byte-identical to before 1.3
            **({"train_pairs": [_train_pair_json(p) for p in self.train_pairs]} if self.train_pairs else {}),
        }


def _train_pair_json(p: TrainPair) -> dict[str, Any]:
    changes = []
    for a in p.changes:
        rec = _annotation_json(a)
        del rec["image_id"]  # the pair's query
        changes.append(rec)
    return {"id": p.id, "query_id": p.query_id, "reference_id": p.reference_id, "changes": changes}


def _annotation_json(a: Annotation) -> dict[str, Any]:
    out = {
        "id": a.id,
        "image_id": a.image_id,
        "category_id": a.category_id,
        "bbox": [float(v) for v in a.bbox],
        "area": float(a.area),
        "iscrowd": a.iscrowd,
        "change": a.change,
    }
    if a.segmentation is not None:
        out["segmentation"] = a.segmentation
    return out


def required_version(
    info: Mapping[str, Any], annotations: Iterable[Annotation], train_pairs: Iterable[TrainPair] = ()
) -> str:
    """The lowest format version that holds this content: ``1.3`` if it has train pairs, ``1.2`` if
    it has train object boxes (``change`` None), ``1.1`` if it uses ``changed``, ``segmentation`` or
    ``info.changes_annotated``, else ``1``."""
    annotations = list(annotations)
    if any(True for _ in train_pairs):
        return "1.3"
    if any(a.change is None for a in annotations):
        return "1.2"
    if "changes_annotated" in info:
        return "1.1"
    for a in annotations:
        if a.change not in CHANGE_KINDS_1_0 or a.segmentation is not None:
            return "1.1"
    return "1"


def read_rgb(path: Path, context: str = "") -> np.ndarray:
    """Decode an image file to RGB uint8, or raise FormatError naming the file."""
    where = f" ({context})" if context else ""
    try:
        if not path.is_file():
            raise FormatError(f"{path}: image file missing{where}")
        data = np.fromfile(str(path), dtype=np.uint8)
    except OSError as exc:
        raise FormatError(f"{path}: image file cannot be read ({exc.strerror or exc}){where}") from None
    img = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if img is None:
        raise FormatError(f"{path}: image file cannot be decoded{where}")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


# --------------------------------------------------------------------------------------------- reading


class _Checker:
    """Field access on one JSON record with errors that name file, record and field."""

    def __init__(self, path: Path, section: str, index: int, record: Any) -> None:
        self.path, self.section, self.index, self.record = path, section, index, record
        rid = record.get("id") if isinstance(record, dict) else None
        self.where = f"{path}: {section}[{index}]" + (f" (id={rid})" if rid is not None else "")
        if not isinstance(record, dict):
            raise FormatError(f"{self.where}: record must be an object, got {type(record).__name__}")

    def fail(self, field_name: str, msg: str) -> FormatError:
        return FormatError(f"{self.where}, field '{field_name}': {msg}")

    def get(self, key: str, types: type | tuple[type, ...], *, nullable: bool = False) -> Any:
        if key not in self.record:
            raise self.fail(key, "missing key")
        value = self.record[key]
        if value is None and nullable:
            return None
        # bool is an int subclass in Python; a JSON true is never a valid id or size.
        if isinstance(value, bool) or not isinstance(value, types):
            names = types.__name__ if isinstance(types, type) else " or ".join(t.__name__ for t in types)
            raise self.fail(key, f"expected {names}{' or null' if nullable else ''}, got {value!r}")
        return value


def _section(path: Path, data: dict, key: str) -> list:
    if key not in data:
        raise FormatError(f"{path}: missing top-level key '{key}'")
    if not isinstance(data[key], list):
        raise FormatError(f"{path}: top-level key '{key}' must be a list")
    return data[key]


def load_benchmark(root: str | Path, *, check_images: bool = True) -> Benchmark:
    """Read and validate a format-v1 folder.

    With ``check_images`` every image file is decoded once to check it exists, decodes and has the
    declared size (the cost of one full read; pass False only where the files were just written).
    """
    root = Path(root)
    path = root / ANNOTATIONS_FILE
    if not path.is_file():
        raise FormatError(f"{path}: no {ANNOTATIONS_FILE} in benchmark folder {root}")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise FormatError(f"{path}: not UTF-8 text (byte {exc.start}: {exc.reason})") from None
    except json.JSONDecodeError as exc:
        raise FormatError(f"{path}: invalid JSON: {exc}") from None
    except RecursionError:
        raise FormatError(f"{path}: invalid JSON: nested too deeply") from None
    if not isinstance(data, dict):
        raise FormatError(f"{path}: top level must be a JSON object")
    bench = parse_benchmark(data, root, path)
    if check_images:
        for im in bench.images:
            img = read_rgb(root / im.file_name, context=f"{path.name}: images id={im.id}, field 'file_name'")
            h, w = img.shape[:2]
            if (w, h) != (im.width, im.height):
                raise FormatError(
                    f"{path}: images id={im.id} ('{im.file_name}'), fields 'width'/'height': "
                    f"declared {im.width}x{im.height}, file is {w}x{h}"
                )
    return bench


def parse_benchmark(data: dict, root: Path, path: Path) -> Benchmark:
    """Validate the JSON content of ``annotations.json`` (``path`` is only used in messages).

    One reader per record kind, in the file's order of dependence: ``info`` (the version decides
    what the rest may hold), images, categories, annotations (on images, of categories), pairs (of
    images), train pairs (of train images, of categories); the first bad record stops the read."""
    info, version = _parse_info(data, path)
    images = _parse_images(data, path)
    by_id = {im.id: im for im in images}
    categories = _parse_categories(data, path)
    cat_ids = {cat.id for cat in categories}
    annotations = _parse_annotations(data, path, by_id, cat_ids, version)
    n_changes = sum(a.change is not None for a in annotations)  # train object boxes are no changes
    if info.get("changes_annotated", True) is False and n_changes:
        raise FormatError(
            f"{path}: info.changes_annotated is false (an LCD-only benchmark) but there are "
            f"{n_changes} annotations of changes"
        )
    pairs = _parse_pairs(data, path, images, by_id)
    train_pairs = []
    if "train_pairs" in data:
        train_pairs = _parse_train_pairs(data, path, by_id, cat_ids, _since(version, "1.3"))
    return Benchmark(root, info, images, categories, annotations, pairs, train_pairs)


def _since(version: str, first: str) -> bool:
    """Whether a file of ``version`` may hold what ``first`` added: each version holds everything
    the ones before do."""
    return READABLE_VERSIONS.index(version) >= READABLE_VERSIONS.index(first)


def _parse_info(data: dict, path: Path) -> tuple[dict, str]:
    """The ``info`` object and its version (one of :data:`READABLE_VERSIONS`, as a string);
    ``changes_annotated``, where given, is a bool in a version of at least 1.1."""
    info = data.get("info")
    if not isinstance(info, dict):
        raise FormatError(f"{path}: top-level key 'info' missing or not an object")
    version = str(info.get("version", ""))
    if version not in READABLE_VERSIONS:
        raise FormatError(
            f"{path}: info.version is {info.get('version')!r}; this reader reads versions "
            f"{list(READABLE_VERSIONS)}"
        )
    annotated = info.get("changes_annotated", True)
    if "changes_annotated" in info and (not _since(version, "1.1") or not isinstance(annotated, bool)):
        raise FormatError(
            f"{path}: info.changes_annotated must be true or false and needs info.version '1.1', "
            f"got {annotated!r} in version {version!r}"
        )
    return info, version


def _parse_images(data: dict, path: Path) -> list[ImageRecord]:
    """The ``images`` section: unique ids, relative file names inside the folder, positive sizes,
    a known role."""
    images: list[ImageRecord] = []
    seen: dict[int, int] = {}
    for i, rec in enumerate(_section(path, data, "images")):
        c = _Checker(path, "images", i, rec)
        iid = c.get("id", int)
        if iid in seen:
            raise c.fail("id", f"duplicate image id {iid} (also images[{seen[iid]}])")
        seen[iid] = i
        file_name = c.get("file_name", str)
        if not file_name or Path(file_name).is_absolute() or ".." in Path(file_name).parts:
            raise c.fail("file_name", f"must be a relative path inside the folder, got {file_name!r}")
        if any(ch < " " for ch in file_name):
            raise c.fail("file_name", f"must not hold control characters, got {file_name!r}")
        width, height = c.get("width", int), c.get("height", int)
        for name, side in (("width", width), ("height", height)):
            if not 0 < side <= MAX_SIDE_PX:
                raise c.fail(name, f"must be positive and at most {MAX_SIDE_PX}, got {side}")
        session = c.get("session", str)
        place = c.get("place", int, nullable=True)
        role = c.get("role", str)
        if role not in ROLES:
            raise c.fail("role", f"unknown role {role!r}; expected one of {list(ROLES)}")
        images.append(ImageRecord(iid, file_name, width, height, session, place, role))
    return images


def _parse_categories(data: dict, path: Path) -> list[Category]:
    """The ``categories`` section: unique ids, a name each."""
    categories: list[Category] = []
    cat_seen: set[int] = set()
    for i, rec in enumerate(_section(path, data, "categories")):
        c = _Checker(path, "categories", i, rec)
        cid = c.get("id", int)
        if cid in cat_seen:
            raise c.fail("id", f"duplicate category id {cid}")
        cat_seen.add(cid)
        categories.append(Category(cid, c.get("name", str)))
    return categories


def _parse_annotations(
    data: dict, path: Path, by_id: Mapping[int, ImageRecord], categories: set[int], version: str
) -> list[Annotation]:
    """The ``annotations`` section: a query's changes (a change kind of its version) and, since 1.2,
    a train image's object boxes (change null); never on a map image; boxes inside their image,
    segmentations (1.1) inside their box."""
    is_1_1 = _since(version, "1.1")
    kinds = CHANGE_KINDS if is_1_1 else CHANGE_KINDS_1_0
    annotations: list[Annotation] = []
    ann_seen: set[int] = set()
    for i, rec in enumerate(_section(path, data, "annotations")):
        c = _Checker(path, "annotations", i, rec)
        aid = c.get("id", int)
        if aid in ann_seen:
            raise c.fail("id", f"duplicate annotation id {aid}")
        ann_seen.add(aid)
        image_id = c.get("image_id", int)
        if image_id not in by_id:
            raise c.fail("image_id", f"no image with id {image_id}")
        im = by_id[image_id]
        if im.role == "map":
            raise c.fail(
                "image_id",
                f"image {image_id} has role 'map'; changes annotate query images, object boxes train images",
            )
        category_id = c.get("category_id", int)
        if category_id not in categories:
            raise c.fail("category_id", f"no category with id {category_id}")
        xyxy, area = _box_and_area(c, im)
        iscrowd = c.get("iscrowd", int) if "iscrowd" in rec else 0
        change = c.get("change", str, nullable=True)
        if im.role == "train":  # an object box for proposal training: there is no reference to change against
            if change is not None:
                raise c.fail(
                    "change",
                    f"image {image_id} is a train image: its annotations are object boxes with change null, "
                    f"got {change!r}",
                )
            if not _since(version, "1.2"):
                raise c.fail("change", "object boxes on train images (change null) need info.version '1.2'")
        elif change is None:
            raise c.fail(
                "change", f"image {image_id} is a query: its annotations need a change kind {list(kinds)}"
            )
        elif change not in kinds:
            hint = " (`changed` needs info.version '1.1')" if change in CHANGE_KINDS else ""
            raise c.fail("change", f"unknown change kind {change!r}; expected one of {list(kinds)}{hint}")
        segmentation = rec.get("segmentation")
        if segmentation is not None:
            if not is_1_1:
                raise c.fail("segmentation", "needs info.version '1.1'")
            _check_region(c, segmentation, im, xyxy)
        x0, y0, x1, y1 = xyxy
        bbox = (x0, y0, x1 - x0, y1 - y0)
        annotations.append(Annotation(aid, image_id, category_id, bbox, area, change, iscrowd, segmentation))
    return annotations


def _parse_pairs(
    data: dict, path: Path, images: Sequence[ImageRecord], by_id: Mapping[int, ImageRecord]
) -> list[Pair]:
    """The ``pairs`` section: each query image paired with exactly one map image (its GT reference)."""
    pairs: list[Pair] = []
    paired: dict[int, int] = {}
    for i, rec in enumerate(_section(path, data, "pairs")):
        c = _Checker(path, "pairs", i, rec)
        qid, rid = c.get("query_id", int), c.get("reference_id", int)
        if qid not in by_id:
            raise c.fail("query_id", f"no image with id {qid}")
        if by_id[qid].role != "query":
            raise c.fail("query_id", f"image {qid} has role '{by_id[qid].role}', expected 'query'")
        if qid in paired:
            raise c.fail(
                "query_id", f"query {qid} already has a pair (pairs[{paired[qid]}]); exactly one allowed"
            )
        if rid not in by_id:
            raise c.fail("reference_id", f"no image with id {rid}")
        if by_id[rid].role != "map":
            raise c.fail("reference_id", f"image {rid} has role '{by_id[rid].role}', expected 'map'")
        paired[qid] = i
        pairs.append(Pair(qid, rid))
    for im in images:
        if im.role == "query" and im.id not in paired:
            raise FormatError(
                f"{path}: images id={im.id}: query image has no entry in 'pairs' (exactly one needed)"
            )
    return pairs


def _parse_train_pairs(
    data: dict, path: Path, by_id: Mapping[int, ImageRecord], categories: set[int], is_1_3: bool
) -> list[TrainPair]:
    """The ``train_pairs`` section (1.3): two train images of one size each, their changes under the
    rules of a query's annotations (a change kind, a box in the train query, an optional segmentation
    inside it)."""
    section = _section(path, data, "train_pairs")
    if not is_1_3:
        raise FormatError(f"{path}: top-level key 'train_pairs' needs info.version '1.3'")
    out: list[TrainPair] = []
    pair_seen: dict[int, int] = {}
    ordered: dict[tuple[int, int], int] = {}
    change_seen: dict[int, str] = {}
    for i, rec in enumerate(section):
        c = _Checker(path, "train_pairs", i, rec)
        tid = c.get("id", int)
        if tid in pair_seen:
            raise c.fail("id", f"duplicate train pair id {tid} (also train_pairs[{pair_seen[tid]}])")
        pair_seen[tid] = i
        ims = []
        for key in ("query_id", "reference_id"):
            iid = c.get(key, int)
            if iid not in by_id:
                raise c.fail(key, f"no image with id {iid}")
            if by_id[iid].role != "train":
                raise c.fail(
                    key, f"image {iid} has role '{by_id[iid].role}'; a train pair joins two 'train' images"
                )
            ims.append(by_id[iid])
        query, ref = ims
        if query.id == ref.id:
            raise c.fail("reference_id", f"image {ref.id} is also the pair's query; a pair joins two images")
        if (query.width, query.height) != (ref.width, ref.height):
            raise c.fail(
                "reference_id",
                f"image {ref.id} is {ref.width}x{ref.height}, the query {query.id} "
                f"{query.width}x{query.height}; a train pair's two images have one size",
            )
        if (query.id, ref.id) in ordered:
            other = ordered[(query.id, ref.id)]
            raise c.fail(
                "reference_id", f"query {query.id} and reference {ref.id} already form train_pairs[{other}]"
            )
        ordered[(query.id, ref.id)] = i
        changes: list[Annotation] = []
        for j, ch in enumerate(c.get("changes", list)):
            cc = _Checker(path, f"train_pairs[{i}] (id={tid}), changes", j, ch)
            cid = cc.get("id", int)
            if cid in change_seen:
                raise cc.fail("id", f"duplicate train-pair change id {cid} (also {change_seen[cid]})")
            change_seen[cid] = f"train_pairs[{i}].changes[{j}]"
            if "image_id" in ch:
                raise cc.fail("image_id", "a train pair's change lies in the pair's query: no image_id")
            category_id = cc.get("category_id", int)
            if category_id not in categories:
                raise cc.fail("category_id", f"no category with id {category_id}")
            xyxy, area = _box_and_area(cc, query)
            iscrowd = cc.get("iscrowd", int) if "iscrowd" in ch else 0
            change = cc.get("change", str)
            if change not in CHANGE_KINDS:
                kinds = list(CHANGE_KINDS)
                raise cc.fail("change", f"unknown change kind {change!r}; expected one of {kinds}")
            segmentation = ch.get("segmentation")
            if segmentation is not None:
                _check_region(cc, segmentation, query, xyxy)
            x0, y0, x1, y1 = xyxy
            bbox = (x0, y0, x1 - x0, y1 - y0)
            changes.append(Annotation(cid, query.id, category_id, bbox, area, change, iscrowd, segmentation))
        out.append(TrainPair(tid, query.id, ref.id, tuple(changes)))
    return out


def _box_and_area(c: _Checker, im: ImageRecord) -> tuple[tuple[float, float, float, float], float]:
    """A record's ``bbox`` (checked against image ``im``), clipped to it as corners ``(x0, y0, x1, y1)``,
    and its ``area``."""
    bbox = c.get("bbox", list)
    if len(bbox) != 4 or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in bbox):
        raise c.fail("bbox", f"expected [x, y, w, h] of 4 numbers, got {bbox!r}")
    try:
        x, y, w, h = (float(v) for v in bbox)
    except OverflowError:
        raise c.fail("bbox", f"number too large in {bbox!r}") from None
    if not all(np.isfinite([x, y, w, h])):
        raise c.fail("bbox", f"non-finite value in {bbox!r}")
    if w <= 0 or h <= 0:
        raise c.fail("bbox", f"box size must be positive, got w={w}, h={h}")
    tol = CLIP_TOLERANCE_PX
    if x < -tol or y < -tol or x + w > im.width + tol or y + h > im.height + tol:
        raise c.fail(
            "bbox", f"box {bbox!r} lies outside image {im.id} ({im.width}x{im.height}) beyond clipping"
        )
    x0, y0 = max(x, 0.0), max(y, 0.0)
    x1, y1 = min(x + w, float(im.width)), min(y + h, float(im.height))
    if x1 - x0 <= 0 or y1 - y0 <= 0:
        raise c.fail("bbox", f"box {bbox!r} is empty after clipping to the image")
    area = c.get("area", (int, float))
    try:
        area = float(area)
    except OverflowError:
        raise c.fail("area", f"number too large: {area!r}") from None
    return (x0, y0, x1, y1), area


def _check_region(c: _Checker, segmentation: Any, im: ImageRecord, xyxy: tuple[float, ...]) -> None:
    """A segmentation must be valid for its image, hold at least one pixel and lie inside the bbox."""
    try:
        mask = segmentation_mask(segmentation, im.height, im.width)
    except SegmentationError as exc:
        raise c.fail("segmentation", str(exc)) from None
    rows, cols = np.nonzero(mask)
    if not rows.size:
        raise c.fail("segmentation", "holds no pixel (no pixel centre inside it)")
    x0, y0, x1, y1 = xyxy
    # the pixels of the box under the centre rule: columns ceil(x0 - 0.5) <= u < ceil(x1 - 0.5)
    u0, u1 = np.ceil(x0 - 0.5), np.ceil(x1 - 0.5)
    v0, v1 = np.ceil(y0 - 0.5), np.ceil(y1 - 0.5)
    if cols.min() < u0 or cols.max() >= max(u1, u0 + 1) or rows.min() < v0 or rows.max() >= max(v1, v0 + 1):
        raise c.fail(
            "segmentation",
            f"its pixels span columns {cols.min()}..{cols.max()}, rows {rows.min()}..{rows.max()}, outside "
            f"the bbox {[x0, y0, x1 - x0, y1 - y0]}",
        )


# --------------------------------------------------------------------------------------------- writing


def write_annotations(bench: Benchmark, root: str | Path) -> Path:
    """Write ``annotations.json`` of ``bench`` into ``root`` (validated first); return its path."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    data = bench.to_json()
    parse_benchmark(data, root, root / ANNOTATIONS_FILE)  # refuse to write what cannot be read back
    path = root / ANNOTATIONS_FILE
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=False) + "\n", encoding="utf-8")
    tmp.replace(path)
    return path


def write_benchmark(bench: Benchmark, root: str | Path) -> Benchmark:
    """Export ``bench`` as a format-v1 folder at ``root`` (images copied) and return it read back."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    same = root.resolve() == bench.root.resolve()
    if not same:
        for file_name in sorted({im.file_name for im in bench.images}):
            dst = root / file_name
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(bench.root / file_name, dst)
    write_annotations(bench, root)
    return load_benchmark(root)


def write_image(path: Path, rgb: np.ndarray) -> None:
    """Write an RGB uint8 image (PNG by extension), creating folders."""
    path.parent.mkdir(parents=True, exist_ok=True)
    ok = cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    if not ok:
        raise OSError(f"{path}: could not write image")


def make_benchmark(
    root: str | Path,
    info: Mapping[str, Any],
    images: Iterable[ImageRecord],
    categories: Iterable[Category],
    annotations: Iterable[Annotation],
    pairs: Iterable[Pair],
    train_pairs: Iterable[TrainPair] = (),
) -> Benchmark:
    """Build a Benchmark from records (for generators and adapters); ``info.version`` is set to the
    lowest version that holds them (:func:`required_version`)."""
    annotations, train_pairs = list(annotations), list(train_pairs)
    info = {**dict(info), "version": required_version(info, annotations, train_pairs)}
    return Benchmark(Path(root), info, list(images), list(categories), annotations, list(pairs), train_pairs)
