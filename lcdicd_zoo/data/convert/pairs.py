"""``convert pairs``: change pairs in two image folders and a mask folder whose files share their stems.

Layout (any of the common image extensions, mixed freely; the three folder names detected or given)::

    SRC/<t0>/<stem>.<ext>    the earlier image: a map image, the GT reference of its pair
    SRC/<t1>/<stem>.<ext>    the later image: a query
    SRC/<mask>/<stem>.<ext>  the change mask of the pair, in t1's pixels
    SRC/list/{train,val,test}.txt  optional split lists: one file name (or stem) of SRC/<t0>/ a line
    SRC/train/<name>.<ext>   optional: independent images for the generic AE (role train)
    SRC/train/{<t0>,<t1>,<mask>}/<stem>.<ext>  optional: train pairs (format 1.3), the same rules

Folder names: ``converter.t0`` / ``t1`` / ``mask`` (all three or none), else the one naming of
:data:`LAYOUTS` whose three folders SRC has (``t0/t1/mask``, ``A/B/label`` as LEVIR-CD / WHU-CD /
open-cd, ``im1/im2/label``). With split lists, ``test`` names the evaluated pairs and ``train`` and
``val`` the train pairs (the zoo holds out its own validation images from the train split); every
pair of SRC must be named by exactly one list. A pair without its mask stops the run
(``missing_mask=error``) or is left out, counted and listed in the summary (``skip``); a missing
partner image always stops it. Image sizes may differ between pairs, not within one.

Each evaluated pair is its own place (place = its index in stem order); sessions ``t0`` / ``t1``. A
train pair's two images are train images (sessions ``t0`` / ``t1``, place unknown) and its mask the
pair's changes in t1's pixels: what a change detector learns from.
"""

from __future__ import annotations

import logging
import typing
from pathlib import Path
from typing import Literal

import numpy as np

from lcdicd_zoo.data.convert.base import IMAGE_EXTS, ConvertError, list_images, match_stems, read_label_map
from lcdicd_zoo.data.convert.builder import BenchmarkBuilder
from lcdicd_zoo.data.convert.converter import Converter

MaskRule = Literal["nonzero", "white", "black"]
MissingMask = Literal["error", "skip"]
MASK_RULES, MISSING_MASK = typing.get_args(MaskRule), typing.get_args(MissingMask)
#: the folder namings detected, (t0, t1, mask), in the order they are tried
LAYOUTS = (("t0", "t1", "mask"), ("A", "B", "label"), ("im1", "im2", "label"))
SPLITS = ("train", "val", "test")  # the split list files SRC/list/<split>.txt
LISTS = "list"
LOSSY = (".jpg", ".jpeg")  # masks whose compression noise leaves faint values around every edge

log = logging.getLogger(__name__)


def binary_change(labels: np.ndarray, rule: str) -> np.ndarray:
    """Change pixels of a binary mask: ``nonzero`` (value > 0), ``white`` (>= 128) or ``black`` (< 128)."""
    if rule == "nonzero":
        return labels > 0
    if rule == "white":
        return labels >= 128
    if rule == "black":
        return labels < 128
    raise ConvertError(f"mask rule must be one of {MASK_RULES}, got {rule!r}")


def _accepted() -> str:
    return ", ".join("/".join(names) for names in LAYOUTS)


def detect_layout(src: Path, given: tuple[str | None, str | None, str | None]) -> tuple[str, str, str] | None:
    """The (t0, t1, mask) folder names of ``src``: ``given`` when all three are set, else the one
    naming of :data:`LAYOUTS` whose three folders exist (None: none does). Refused: only some of
    ``given`` set, and two namings that both fit."""
    if any(g is not None for g in given):
        if any(g is None for g in given):
            raise ConvertError(
                "converter.t0, converter.t1, converter.mask: name all three folders or none, "
                f"got {list(given)}"
            )
        return tuple(str(g) for g in given)  # type: ignore[return-value]
    fits = [names for names in LAYOUTS if all((src / n).is_dir() for n in names)]
    if len(fits) > 1:
        both = " and ".join("/".join(n) for n in fits)
        raise ConvertError(
            f"{src}: two pair layouts fit ({both}); "
            "name one: converter.t0=... converter.t1=... converter.mask=..."
        )
    return fits[0] if fits else None


def read_split_lists(src: Path) -> dict[str, list[tuple[int, str]]]:
    """``src/list/<split>.txt`` of each split present: (line number, name) of its non-blank lines
    (``#`` starts a comment line). Refused: a ``list/`` folder without ``test.txt``."""
    folder = src / LISTS
    if not folder.is_dir():
        return {}
    lists: dict[str, list[tuple[int, str]]] = {}
    for split in SPLITS:
        path = folder / f"{split}.txt"
        if path.is_file():
            lines = path.read_text(encoding="utf-8").splitlines()
            lists[split] = [
                (i, ln.strip())
                for i, ln in enumerate(lines, 1)
                if ln.strip() and not ln.strip().startswith("#")
            ]
    if "test" not in lists:
        raise ConvertError(
            f"{folder}: split lists without test.txt (the evaluated pairs); found {sorted(lists)}"
        )
    return lists


class PairsConverter(Converter):
    def __init__(
        self,
        mask_rule: MaskRule = "nonzero",
        category: str = "change",
        t0: str | None = None,
        t1: str | None = None,
        mask: str | None = None,
        missing_mask: MissingMask = "error",
    ) -> None:
        if mask_rule not in MASK_RULES:
            raise ConvertError(f"converter.mask_rule must be one of {MASK_RULES}, got {mask_rule!r}")
        if missing_mask not in MISSING_MASK:
            raise ConvertError(f"converter.missing_mask must be one of {MISSING_MASK}, got {missing_mask!r}")
        for key, name in (("t0", t0), ("t1", t1), ("mask", mask)):
            if name is not None and (not str(name) or "/" in str(name) or str(name) in (".", "..")):
                raise ConvertError(f"converter.{key}: expected a folder name of SRC, got {name!r}")
        self.mask_rule, self.category, self.missing_mask = mask_rule, category, missing_mask
        self.given = (t0, t1, mask)

    def convert(self, src: Path, out: BenchmarkBuilder) -> None:
        self._noisy: list[tuple[Path, int]] = []  # lossy masks under nonzero: (file, pixels of 1..127)
        self._convert(src, out)
        noisy = self._noisy
        if noisy:
            faint = sum(n for _, n in noisy)
            files = str(noisy[0][0]) + (f" and {len(noisy) - 1} more" if len(noisy) > 1 else "")
            log.warning(
                "converter.mask_rule=nonzero reads %d JPEG mask(s) (%s): their compression noise, %d pixels "
                "of value 1..127, becomes changes; converter.mask_rule=white counts only values >= 128",
                len(noisy), files, faint,
            )  # fmt: skip

    def _changed(self, mask: Path) -> np.ndarray:
        """The mask's change pixels (int64 0 / 1) under the rule; a lossy mask's faint pixels noted."""
        labels = read_label_map(mask)
        if self.mask_rule == "nonzero" and mask.suffix.lower() in LOSSY:
            self._noisy.append((mask, int(((labels > 0) & (labels < 128)).sum())))
        return binary_change(labels, self.mask_rule).astype(np.int64)

    def _pairs(
        self, root: Path, names: tuple[str, str, str], out: BenchmarkBuilder
    ) -> tuple[dict[str, tuple[Path, Path, Path]], set[str]]:
        """stem -> (t0, t1, mask) files of the three folders under ``root``, and every stem of a t0 /
        t1 pair. A t0 / t1 image without its partner is refused; a pair without its mask is refused
        or, under ``missing_mask=skip``, left out (counted, listed)."""
        t0, t1, mk = names
        images = {f"{t0}/": list_images(root / t0, f"{t0}/ of a pairs folder"),
                  f"{t1}/": list_images(root / t1, f"{t1}/ of a pairs folder")}  # fmt: skip
        masks = list_images(root / mk, f"{mk}/ of a pairs folder")
        stems = match_stems(images, root)
        if self.missing_mask == "error":
            match_stems({**images, f"{mk}/": masks}, root)
        else:
            extra = sorted(set(masks) - set(stems))
            if extra:  # a mask without its images is still a missing partner
                match_stems({**images, f"{mk}/": masks}, root)
            for stem in stems:
                if stem not in masks:
                    out.leave_out(
                        "pairs without a mask (converter.missing_mask=skip)", images[f"{t1}/"][stem]
                    )
        pairs = {s: (images[f"{t0}/"][s], images[f"{t1}/"][s], masks[s]) for s in stems if s in masks}
        return pairs, set(stems)

    def _convert(self, src: Path, out: BenchmarkBuilder) -> None:
        names = detect_layout(src, self.given)
        if names is None:
            found = sorted(p.name + "/" for p in src.iterdir() if p.is_dir() and not p.name.startswith("."))
            raise ConvertError(
                f"{src}: no known pair layout: found folders {found}; expected {_accepted()} "
                "(or name them: converter.t0=... converter.t1=... converter.mask=...)"
            )
        t0, t1, mk = names
        lists = read_split_lists(src)
        out.remarks.append(
            f"layout: t0 = {t0}/, t1 = {t1}/, mask = {mk}/"
            + (f"; split lists {', '.join(f'{LISTS}/{s}.txt' for s in lists)}" if lists else "")
        )
        classes = {1: ("changed", self.category)}
        pairs, stems = self._pairs(src, names, out)
        split = self._split(src, names[0], pairs, stems, lists) if lists else dict.fromkeys(pairs, "test")
        for place, stem in enumerate(s for s in sorted(pairs) if split[s] == "test"):
            f0, f1, fm = pairs[stem]
            ref = out.add_image(f0, f"map/{f0.name}", "map", "t0", place)
            query = out.add_image(f1, f"query/{f1.name}", "query", "t1", place)
            out.add_pair(query, ref, aligned=True)
            out.add_changes(query, self._changed(fm), classes, fm)
        for stem in sorted(s for s in pairs if split[s] != "test"):
            f0, f1, fm = pairs[stem]
            ref = out.add_image(f0, f"train/t0/{f0.name}", "train", "t0", None)
            query = out.add_image(f1, f"train/t1/{f1.name}", "train", "t1", None)
            out.add_train_pair(query, ref, self._changed(fm), classes, fm)
            out.notes[f"train pairs from {LISTS}/{split[stem]}.txt"] += 1
        train = src / "train"
        if not train.exists():
            return
        for path in list_images(train, "train/ of a pairs folder", subfolders=names).values():
            out.add_image(path, f"train/{path.name}", "train", "train", None)
        present = [k for k in names if (train / k).is_dir()]
        if not present:
            return
        if len(present) < len(names):
            missing = [f"train/{k}/" for k in names if k not in present]
            raise ConvertError(f"{train}: train pairs need {t0}/, {t1}/ and {mk}/ folders; missing {missing}")
        train_pairs, _ = self._pairs(train, names, out)
        for stem in sorted(train_pairs):
            f0, f1, fm = train_pairs[stem]
            ref = out.add_image(f0, f"train/t0/{f0.name}", "train", "t0", None)
            query = out.add_image(f1, f"train/t1/{f1.name}", "train", "t1", None)
            out.add_train_pair(query, ref, self._changed(fm), classes, fm)

    def _split(
        self,
        src: Path,
        t0: str,
        pairs: dict[str, tuple[Path, Path, Path]],
        stems: set[str],
        lists: dict[str, list[tuple[int, str]]],
    ) -> dict[str, str]:
        """stem -> its split by the lists (a line is a file name of ``<t0>/`` or its stem). Refused: a
        line naming no pair, a pair named twice, a kept pair named by no list. A listed pair left out
        for its mask stays left out."""
        split: dict[str, str] = {}
        for name, entries in lists.items():
            path = src / LISTS / f"{name}.txt"
            for line, entry in entries:
                ext = Path(entry).suffix.lower()
                stem = entry if entry in stems or ext not in IMAGE_EXTS else Path(entry).stem
                if stem not in stems:
                    raise ConvertError(f"{path}: line {line}: {entry!r} names no image of {src / t0}/")
                if stem in split:
                    raise ConvertError(f"{path}: line {line}: {entry!r} is also in {LISTS}/{split[stem]}.txt")
                split[stem] = name
        unlisted = sorted(s for s in pairs if s not in split)
        if unlisted:
            more = f" and {len(unlisted) - 1} more" if len(unlisted) > 1 else ""
            named = ", ".join(f"{LISTS}/{s}.txt" for s in lists)
            raise ConvertError(f"{pairs[unlisted[0]][0]}: in no split list ({named}){more}")
        return split
