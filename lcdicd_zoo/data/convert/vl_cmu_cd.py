"""``convert vl_cmu_cd``: VL-CMU-CD, in its raw layout or the binary 512x512 variant.

Raw layout (optionally one level deeper under ``train/`` and ``test/``)::

    SRC/<video_id>/RGB/1_XX.png   t0 (map, the GT reference)
    SRC/<video_id>/RGB/2_XX.png   t1 (query)
    SRC/<video_id>/GT/gtXX.png    class map of the pair (palette indices or grey values, t1's pixels)

A pixel is changed where its class is at least ``min_change_class`` and not ``ignore_value`` (255,
sky); ignored pixels count as unchanged and are reported. Each class keeps its own components and is
the annotation's category (``class_<k>``, or ``class_names[k]``); the change kind is ``changed``.

Binary layout::

    SRC/{train,test}/{t0,t1,mask}/<vid>_1_<seq>_<angle>.png    mask: nonzero = changed

``<angle>`` 0 is the unrotated pair; the rotated copies (augmentations) are left out unless
``all_angles``. ``train/`` becomes role ``train``, its pairs train pairs (format 1.3: t1 the train
query, t0 its reference, the change map by the rules above), ``test/`` the map and queries; in the raw
layout the same holds when the ``train/`` / ``test/`` level exists, else every pair is a map / query
pair.
"""

from __future__ import annotations

import re
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Literal

import numpy as np

from lcdicd_zoo.data.convert.base import (
    ConvertError,
    list_images,
    match_stems,
    read_label_map,
    require_dir,
)
from lcdicd_zoo.data.convert.builder import BenchmarkBuilder
from lcdicd_zoo.data.convert.converter import Converter
from lcdicd_zoo.markers import Max, Min, NonNegativeInt

Layout = Literal["auto", "raw", "binary"]
LAYOUTS = typing.get_args(Layout)
SPLITS = ("train", "test")
_RGB = re.compile(r"^([12])_(.+)$")
_GT = re.compile(r"^gt(.+)$")
_ANGLE = re.compile(r"^(.+)_(\d+)$")


def detect_layout(src: Path) -> str:
    """``binary`` when ``train/`` or ``test/`` holds ``t0``, ``t1`` and ``mask``; ``raw`` when video
    folders with ``RGB/`` and ``GT/`` are found (directly or under ``train/`` / ``test/``)."""
    if any(all((src / s / k).is_dir() for k in ("t0", "t1", "mask")) for s in SPLITS):
        return "binary"
    roots = [src / s for s in SPLITS if (src / s).is_dir()] or [src]
    if any((v / "RGB").is_dir() for r in roots for v in r.iterdir() if v.is_dir()):
        return "raw"
    raise ConvertError(
        f"{src}: neither VL-CMU-CD layout found: expected <video_id>/RGB and <video_id>/GT folders (raw), "
        f"or {{train,test}}/{{t0,t1,mask}} (binary)"
    )


class VLCMUCDConverter(Converter):
    def __init__(
        self,
        layout: Layout = "auto",
        min_change_class: NonNegativeInt = 2,
        ignore_value: Annotated[int, Min(0), Max(255)] = 255,
        class_names: Mapping[int, str] | None = None,
        all_angles: bool = False,
    ) -> None:
        if layout not in LAYOUTS:
            raise ConvertError(f"converter.layout must be one of {LAYOUTS}, got {layout!r}")
        self.layout, self.min_change_class, self.ignore_value = (
            layout,
            int(min_change_class),
            int(ignore_value),
        )
        self.class_names = {int(k): str(v) for k, v in (class_names or {}).items()}
        self.all_angles = bool(all_angles)

    def convert(self, src: Path, out: BenchmarkBuilder) -> None:
        layout = detect_layout(src) if self.layout == "auto" else self.layout
        out.notes[f"layout: {layout}"] += 1
        if layout == "binary":
            self._binary(src, out)
        else:
            self._raw(src, out)

    # ------------------------------------------------------------------------------------------- raw

    def _raw(self, src: Path, out: BenchmarkBuilder) -> None:
        splits = [s for s in SPLITS if (src / s).is_dir()]
        roots = [(src / s, s) for s in splits] if splits else [(src, "test")]
        place = 0
        for root, split in roots:
            videos = sorted(v for v in root.iterdir() if v.is_dir() and not v.name.startswith("."))
            if not videos:
                raise ConvertError(f"{root}: no video folders (expected <video_id>/RGB and <video_id>/GT)")
            for video in videos:
                rgb = list_images(require_dir(video / "RGB", "RGB/ of a raw VL-CMU-CD video"), "RGB/")
                gts = list_images(require_dir(video / "GT", "GT/ of a raw VL-CMU-CD video"), "GT/")
                by_time: dict[str, dict[str, Path]] = {"RGB/1_": {}, "RGB/2_": {}, "GT/gt": {}}
                for stem, path in rgb.items():
                    m = _RGB.match(stem)
                    if not m:
                        raise ConvertError(f"{path}: unknown file in RGB/ (expected 1_XX or 2_XX images)")
                    by_time[f"RGB/{m.group(1)}_"][m.group(2)] = path
                for stem, path in gts.items():
                    m = _GT.match(stem)
                    if not m:
                        raise ConvertError(f"{path}: unknown file in GT/ (expected gtXX images)")
                    by_time["GT/gt"][m.group(1)] = path
                for xx in match_stems(by_time, video):
                    t0, t1, gt = (by_time[k][xx] for k in ("RGB/1_", "RGB/2_", "GT/gt"))
                    stem, stem1 = f"{video.name}_{xx}{t0.suffix}", f"{video.name}_{xx}{t1.suffix}"
                    if split == "train":
                        ref = out.add_image(t0, f"train/t0/{stem}", "train", "t0", None)
                        query = out.add_image(t1, f"train/t1/{stem1}", "train", "t1", None)
                        out.add_train_pair(query, ref, *self._classes(read_label_map(gt), out), gt)
                        continue
                    ref = out.add_image(t0, f"map/{stem}", "map", "t0", place)
                    query = out.add_image(t1, f"query/{stem1}", "query", "t1", place)
                    out.add_pair(query, ref, aligned=True)
                    out.add_changes(query, *self._classes(read_label_map(gt), out), gt)
                    place += 1

    def _classes(self, labels: np.ndarray, out: BenchmarkBuilder) -> tuple[np.ndarray, dict]:
        ignored = labels == self.ignore_value
        out.notes[f"GT pixels of value {self.ignore_value} (ignore) counted as unchanged"] += int(
            ignored.sum()
        )
        changed = (labels >= self.min_change_class) & ~ignored
        kept = np.where(changed, labels, 0)
        classes = {
            int(v): ("changed", self.class_names.get(int(v), f"class_{int(v)}")) for v in np.unique(kept) if v
        }
        return kept, classes

    # ---------------------------------------------------------------------------------------- binary

    def _binary(self, src: Path, out: BenchmarkBuilder) -> None:
        splits = [s for s in SPLITS if (src / s).is_dir()]
        place = 0
        for split in splits:
            root = src / split
            folders = {
                f"{k}/": list_images(root / k, f"{split}/{k}/ of binary VL-CMU-CD")
                for k in ("t0", "t1", "mask")
            }
            for stem in match_stems(folders, root):
                m = _ANGLE.match(stem)
                if not m:
                    raise ConvertError(
                        f"{folders['t0/'][stem]}: unknown file name (expected <vid>_1_<seq>_<angle>.png)"
                    )
                if int(m.group(2)) != 0 and not self.all_angles:
                    out.notes["rotated copies left out (all_angles=false)"] += 1
                    continue
                t0, t1, mask = (folders[f"{k}/"][stem] for k in ("t0", "t1", "mask"))
                changed = (read_label_map(mask) > 0).astype(np.int64)
                if split == "train":
                    ref = out.add_image(t0, f"train/t0/{t0.name}", "train", "t0", None)
                    query = out.add_image(t1, f"train/t1/{t1.name}", "train", "t1", None)
                    out.add_train_pair(query, ref, changed, {1: ("changed", "change")}, mask)
                    continue
                ref = out.add_image(t0, f"map/{t0.name}", "map", "t0", place)
                query = out.add_image(t1, f"query/{t1.name}", "query", "t1", place)
                out.add_pair(query, ref, aligned=True)
                out.add_changes(query, changed, {1: ("changed", "change")}, mask)
                place += 1
