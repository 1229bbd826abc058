"""``convert pairs``: generic ``t0/``, ``t1/``, ``mask/`` folders whose files share their stems.

Layout (any of the common image extensions, mixed freely)::

    SRC/t0/<stem>.<ext>     the earlier image: a map image, the GT reference of its pair
    SRC/t1/<stem>.<ext>     the later image: a query
    SRC/mask/<stem>.<ext>   the change mask of the pair, in t1's pixels
    SRC/train/<name>.<ext>  optional: independent images for the generic AE (role train)
    SRC/train/{t0,t1,mask}/<stem>.<ext>  optional: train pairs (format 1.3), the same rules as above

Each pair is its own place (place = the pair's index in stem order); sessions ``t0`` / ``t1``. A train
pair's two images are train images (sessions ``t0`` / ``t1``, place unknown) and its mask the pair's
changes in t1's pixels: what a change detector learns from.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from lcdicd_zoo.data.convert.base import ConvertError, list_images, match_stems, read_label_map
from lcdicd_zoo.data.convert.builder import BenchmarkBuilder
from lcdicd_zoo.data.convert.converter import Converter

MASK_RULES = ("nonzero", "white", "black")
PAIR_FOLDERS = ("t0", "t1", "mask")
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


class PairsConverter(Converter):
    def __init__(self, mask_rule: str = "nonzero", category: str = "change") -> None:
        if mask_rule not in MASK_RULES:
            raise ConvertError(f"converter.mask_rule must be one of {MASK_RULES}, got {mask_rule!r}")
        self.mask_rule, self.category = mask_rule, category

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

    def _convert(self, src: Path, out: BenchmarkBuilder) -> None:
        folders = {f"{k}/": list_images(src / k, f"{k}/ of a pairs folder") for k in ("t0", "t1", "mask")}
        classes = {1: ("changed", self.category)}
        for place, stem in enumerate(match_stems(folders, src)):
            t0, t1, mask = (folders[f"{k}/"][stem] for k in ("t0", "t1", "mask"))
            ref = out.add_image(t0, f"map/{t0.name}", "map", "t0", place)
            query = out.add_image(t1, f"query/{t1.name}", "query", "t1", place)
            out.add_pair(query, ref, aligned=True)
            out.add_changes(query, self._changed(mask), classes, mask)
        train = src / "train"
        if not train.exists():
            return
        for path in list_images(train, "train/ of a pairs folder", subfolders=PAIR_FOLDERS).values():
            out.add_image(path, f"train/{path.name}", "train", "train", None)
        present = [k for k in PAIR_FOLDERS if (train / k).is_dir()]
        if not present:
            return
        if len(present) < len(PAIR_FOLDERS):
            missing = [f"train/{k}/" for k in PAIR_FOLDERS if k not in present]
            raise ConvertError(f"{train}: train pairs need t0/, t1/ and mask/ folders; missing {missing}")
        pairs = {f"{k}/": list_images(train / k, f"train/{k}/ of a pairs folder") for k in PAIR_FOLDERS}
        for stem in match_stems(pairs, train):
            t0, t1, mask = (pairs[f"{k}/"][stem] for k in PAIR_FOLDERS)
            ref = out.add_image(t0, f"train/t0/{t0.name}", "train", "t0", None)
            query = out.add_image(t1, f"train/t1/{t1.name}", "train", "t1", None)
            out.add_train_pair(query, ref, self._changed(mask), classes, mask)
