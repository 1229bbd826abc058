"""``convert changesim``: ChangeSim's query sequences with their aligned t0 references.

Layout (only the folders below are read; ``pose/``, ``t0/idx/`` and the others may be there)::

    SRC/Query/Query_Seq_{Train,Test}/<Warehouse_N>/<Seq_k>/rgb/<i>.png                  query (t1)
    SRC/Query/Query_Seq_{Train,Test}/<Warehouse_N>/<Seq_k>/t0/rgb/<i>.png               its reference
    SRC/Query/Query_Seq_{Train,Test}/<Warehouse_N>/<Seq_k>/change_segmentation/<i>.png  change map

A change map's value ``v`` (a palette index or grey value; a colour-coded map is read through
``idx2color.txt``, 256 lines ``[r g b]``, line ``v`` the colour of value ``v``) holds the change type
``v // 50`` (0 static = unchanged, 1 new -> ``appeared``, 2 missing -> ``disappeared``, 3 rotated ->
``changed``, 4 replaced -> ``replaced``) and the semantic class ``v % 50`` (the category, named by
``class_names``). ``Query_Seq_Train`` becomes role ``train`` (queries and references), each pair a
train pair with its change map (format 1.3), unless ``include_train`` is false; ``Query_Seq_Test`` the
map and queries. Each test pair is its own place.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from lcdicd_zoo.data.convert.base import (
    ConvertError,
    list_images,
    match_stems,
    read_colours,
    read_label_map,
    require_dir,
)
from lcdicd_zoo.data.convert.builder import BenchmarkBuilder
from lcdicd_zoo.data.convert.converter import Converter

#: change type (value // 50) -> change kind; type 0 (static) is no change
CHANGE_TYPES = {1: "appeared", 2: "disappeared", 3: "changed", 4: "replaced"}
_COLOUR_LINE = re.compile(r"^\s*\[?\s*(\d+)[\s,]+(\d+)[\s,]+(\d+)\s*\]?\s*$")


def read_idx2color(path: Path) -> np.ndarray:
    """``idx2color.txt``: (256, 3) uint8, row ``v`` the RGB colour of value ``v``."""
    if not path.is_file():
        raise ConvertError(
            f"{path}: missing (colour-coded change maps need idx2color.txt; or set converter.idx2color)"
        )
    lines = [ln for ln in path.read_text(encoding="utf-8").splitlines() if ln.strip()]
    rows = []
    for i, line in enumerate(lines):
        m = _COLOUR_LINE.match(line)
        if not m:
            raise ConvertError(f"{path}: line {i + 1} is not a colour [r g b]: {line!r}")
        rows.append([int(g) for g in m.groups()])
    if len(rows) != 256 or max(max(r) for r in rows) > 255:
        raise ConvertError(f"{path}: expected 256 lines of colours [r g b] in 0..255, got {len(rows)} lines")
    return np.asarray(rows, dtype=np.uint8)


def colours_to_values(rgb: np.ndarray, table: np.ndarray, source: Path) -> np.ndarray:
    """Map each pixel's colour to its value through ``table`` (vectorised lookup of packed colours)."""
    keys = table.astype(np.int64) @ np.array([65536, 256, 1])
    order = np.argsort(keys, kind="stable")  # a colour listed twice maps to its first value
    sorted_keys = keys[order]
    px = rgb.reshape(-1, 3).astype(np.int64) @ np.array([65536, 256, 1])
    pos = np.clip(np.searchsorted(sorted_keys, px), 0, keys.size - 1)
    found = sorted_keys[pos] == px
    if not found.all():
        c = rgb.reshape(-1, 3)[np.flatnonzero(~found)[0]]
        raise ConvertError(f"{source}: colour {c.tolist()} is not in idx2color.txt")
    return order[pos].reshape(rgb.shape[:2]).astype(np.int64)


class ChangeSimConverter(Converter):
    def __init__(
        self,
        class_names: Sequence[str] = (),
        idx2color: str | None = None,
        include_train: bool = True,
    ) -> None:
        self.class_names, self.idx2color = list(class_names), idx2color
        self.include_train = bool(include_train)
        self._table: np.ndarray | None = None

    def _values(self, path: Path, src: Path) -> np.ndarray:
        try:
            return read_label_map(path)
        except ConvertError as exc:
            if "colour image" not in str(exc):
                raise
        if self._table is None:
            self._table = read_idx2color(Path(self.idx2color) if self.idx2color else src / "idx2color.txt")
        return colours_to_values(read_colours(path), self._table, path)

    def _classes(self, values: np.ndarray, source: Path) -> dict[int, tuple[str, str]]:
        out = {}
        for v in np.unique(values).tolist():
            kind, cls = divmod(int(v), 50)
            if kind == 0:
                continue
            if kind not in CHANGE_TYPES:
                raise ConvertError(f"{source}: value {v} has change type {kind} (expected 0..4, value // 50)")
            name = self.class_names[cls] if cls < len(self.class_names) else f"class_{cls}"
            out[int(v)] = (CHANGE_TYPES[kind], name)
        return out

    def convert(self, src: Path, out: BenchmarkBuilder) -> None:
        query_root = require_dir(src / "Query", "Query/ of ChangeSim")
        splits = [("Query_Seq_Train", "train")] if self.include_train else []
        splits.append(("Query_Seq_Test", "test"))
        place = 0
        for folder, split in splits:
            split_root = require_dir(query_root / folder, f"Query/{folder}/ of ChangeSim")
            seqs = sorted(p for p in split_root.glob("*/*") if p.is_dir() and not p.name.startswith("."))
            if not seqs:
                raise ConvertError(f"{split_root}: no <Warehouse_N>/<Seq_k> folders")
            for seq in seqs:
                tag = f"{seq.parent.name}_{seq.name}"
                files = {
                    "rgb/": list_images(seq / "rgb", f"{tag} rgb/"),
                    "t0/rgb/": list_images(seq / "t0" / "rgb", f"{tag} t0/rgb/"),
                }
                files["change_segmentation/"] = list_images(
                    seq / "change_segmentation", f"{tag} change_segmentation/"
                )
                for i in match_stems(files, seq):
                    t1, t0 = files["rgb/"][i], files["t0/rgb/"][i]
                    seg = files["change_segmentation/"][i]
                    values = self._values(seg, src)
                    classes = self._classes(values, seg)
                    changed = np.where(np.isin(values, list(classes)), values, 0)
                    if split == "train":
                        ref = out.add_image(t0, f"train/{tag}_t0_{t0.name}", "train", "t0", None)
                        query = out.add_image(t1, f"train/{tag}_{t1.name}", "train", "t1", None)
                        out.add_train_pair(query, ref, changed, classes, seg)
                        continue
                    ref = out.add_image(t0, f"map/{tag}_{t0.name}", "map", "t0", place)
                    query = out.add_image(t1, f"query/{tag}_{t1.name}", "query", "t1", place)
                    out.add_pair(query, ref, aligned=True)
                    out.add_changes(query, changed, classes, seg)
                    place += 1
