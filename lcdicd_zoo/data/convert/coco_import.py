"""Change annotations from a COCO file (a CVAT or Label Studio export) onto converted query images."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from lcdicd_zoo.data.convert.base import ConvertError
from lcdicd_zoo.data.format_v1 import CHANGE_KINDS


def read_coco(path: Path) -> dict[str, Any]:
    """The COCO file's JSON: an object with ``images``, ``annotations`` and ``categories`` lists."""
    if not path.is_file():
        raise ConvertError(f"{path}: annotation file missing")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ConvertError(f"{path}: invalid JSON: {exc}") from None
    lists = isinstance(data, dict) and all(isinstance(data.get(k), list) for k in ("images", "annotations"))
    if not lists:
        raise ConvertError(f"{path}: not a COCO file (needs top-level 'images' and 'annotations' lists)")
    return data


def coco_stems(data: Mapping[str, Any], path: Path) -> dict[int, str]:
    """COCO image id -> the stem of its ``file_name`` (the key used to find the query image)."""
    out = {}
    for i, im in enumerate(data["images"]):
        ok = isinstance(im, dict) and isinstance(im.get("id"), int) and isinstance(im.get("file_name"), str)
        if not ok:
            raise ConvertError(f"{path}: images[{i}] needs an integer 'id' and a 'file_name'")
        out[im["id"]] = Path(im["file_name"].replace("\\", "/")).stem
    return out


def change_kind(ann: Mapping[str, Any]) -> str:
    """The change kind of a COCO annotation: its ``change`` key, else its ``attributes.change`` (how
    CVAT exports an attribute), else ``changed``."""
    attrs = ann.get("attributes") if isinstance(ann.get("attributes"), dict) else {}
    return str(ann.get("change", attrs.get("change", "changed")))


def coco_annotations(
    data: Mapping[str, Any], path: Path, sizes: Mapping[int, tuple[int, int]]
) -> list[dict[str, Any]]:
    """The annotations of the COCO file as plain records (``image_id`` = the COCO image id) with
    ``bbox``, ``category`` (name), ``change``, ``segmentation`` (None for an empty one), ``area`` and
    ``iscrowd``; ``sizes`` gives each COCO image's (width, height) expected by the benchmark."""
    cats = {c.get("id"): c.get("name") for c in data.get("categories", []) if isinstance(c, dict)}
    images = {im["id"]: im for im in data["images"]}
    for iid, (w, h) in sizes.items():
        im = images[iid]
        if (im.get("width"), im.get("height")) not in ((w, h), (None, None)):
            raise ConvertError(
                f"{path}: images id={iid} ('{im['file_name']}') is {im.get('width')}x{im.get('height')}, "
                f"the converted query is {w}x{h}"
            )
    out = []
    for i, ann in enumerate(data["annotations"]):
        where = f"{path}: annotations[{i}]"
        if not isinstance(ann, dict) or ann.get("image_id") not in images:
            raise ConvertError(f"{where}: 'image_id' names no image of the file")
        if ann["image_id"] not in sizes:
            continue  # an image the caller does not use is refused by the caller, not here
        bbox = ann.get("bbox")
        if not (isinstance(bbox, list) and len(bbox) == 4 and all(isinstance(v, (int, float)) for v in bbox)):
            raise ConvertError(f"{where}, field 'bbox': expected [x, y, w, h], got {bbox!r}")
        if ann.get("category_id") not in cats:
            raise ConvertError(f"{where}, field 'category_id': no category {ann.get('category_id')!r}")
        kind = change_kind(ann)
        if kind not in CHANGE_KINDS:
            raise ConvertError(f"{where}, field 'change': unknown kind {kind!r}; one of {list(CHANGE_KINDS)}")
        seg = ann.get("segmentation")
        out.append(
            {
                "image_id": ann["image_id"],
                "bbox": tuple(float(v) for v in bbox),
                "category": str(cats[ann["category_id"]]),
                "change": kind,
                "segmentation": seg if seg not in (None, [], {}) else None,
                "area": float(ann.get("area") or bbox[2] * bbox[3]),
                "iscrowd": int(ann.get("iscrowd", 0)),
            }
        )
    return out
