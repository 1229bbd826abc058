"""``convert pairs``: generic ``t0/``, ``t1/``, ``mask/`` folders whose files share their stems.

Layout (any of the common image extensions, mixed freely)::

    SRC/t0/<stem>.<ext>     the earlier image: a map image, the GT reference of its pair
    SRC/t1/<stem>.<ext>     the later image: a query
    SRC/mask/<stem>.<ext>   the change mask of the pair, in t1's pixels
    SRC/train/<name>.<ext>  optional: independent images for the generic AE (role train)

Each pair is its own place (place = the pair's index in stem order); sessions ``t0`` / ``t1``.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from lcdicd_zoo.data.convert.base import ConvertError, list_images, match_stems, read_label_map
from lcdicd_zoo.data.convert.builder import BenchmarkBuilder
from lcdicd_zoo.data.convert.converter import Converter

MASK_RULES = ("nonzero", "white", "black")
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
        folders = {f"{k}/": list_images(src / k, f"{k}/ of a pairs folder") for k in ("t0", "t1", "mask")}
        noisy: list[tuple[Path, int]] = []  # lossy masks under nonzero: (file, its pixels of value 1..127)
        for place, stem in enumerate(match_stems(folders, src)):
            t0, t1, mask = (folders[f"{k}/"][stem] for k in ("t0", "t1", "mask"))
            ref = out.add_image(t0, f"map/{t0.name}", "map", "t0", place)
            query = out.add_image(t1, f"query/{t1.name}", "query", "t1", place)
            out.add_pair(query, ref, aligned=True)
            labels = read_label_map(mask)
            if self.mask_rule == "nonzero" and mask.suffix.lower() in LOSSY:
                noisy.append((mask, int(((labels > 0) & (labels < 128)).sum())))
            changed = binary_change(labels, self.mask_rule)
            out.add_changes(query, changed.astype(np.int64), {1: ("changed", self.category)}, mask)
        if noisy:
            faint = sum(n for _, n in noisy)
            files = str(noisy[0][0]) + (f" and {len(noisy) - 1} more" if len(noisy) > 1 else "")
            log.warning(
                "converter.mask_rule=nonzero reads %d JPEG mask(s) (%s): their compression noise, %d pixels "
                "of value 1..127, becomes changes; converter.mask_rule=white counts only values >= 128",
                len(noisy), files, faint,
            )  # fmt: skip
        if (src / "train").exists():
            for path in list_images(src / "train", "train/ of a pairs folder").values():
                out.add_image(path, f"train/{path.name}", "train", "train", None)
