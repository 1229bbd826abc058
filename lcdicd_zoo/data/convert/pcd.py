"""``convert pcd``: the Panoramic Change Detection dataset (TSUNAMI, GSV), raw layout.

Layout::

    SRC/{GSV,TSUNAMI}/t0/<index>.jpg     t0 (map, the GT reference)
    SRC/{GSV,TSUNAMI}/t1/<index>.jpg     t1 (query)
    SRC/{GSV,TSUNAMI}/mask/<index>.png   changed pixels are black (grey value < 128)

``<index>`` is an integer. With ``fold = k`` (0..4, the usual 5-fold protocol) the test fold holds
the images with ``2k <= index mod 10 < 2k + 2``: those become map / query pairs, the others role
``train`` and train pairs (format 1.3: t1 the train query, t0 its reference, with their masks); with
``fold: null`` every pair is a map / query pair. Category ``change``, kind ``changed``.
"""

from __future__ import annotations

import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Literal

import numpy as np

from lcdicd_zoo.data.convert.base import ConvertError, list_images, match_stems, read_label_map
from lcdicd_zoo.data.convert.builder import BenchmarkBuilder
from lcdicd_zoo.data.convert.converter import Converter
from lcdicd_zoo.data.convert.pairs import binary_change
from lcdicd_zoo.markers import Len, Max, Min

Subset = Literal["GSV", "TSUNAMI"]
SUBSETS = typing.get_args(Subset)


def in_test_fold(index: int, fold: int) -> bool:
    """The 5-fold rule: image ``index`` is in test fold ``fold`` iff 2 fold <= index mod 10 < 2 fold + 2."""
    return 2 * fold <= index % 10 < 2 * fold + 2


class PCDConverter(Converter):
    def __init__(
        self,
        subsets: Annotated[Sequence[Subset], Len(1)] = SUBSETS,
        fold: Annotated[int, Min(0), Max(4)] | None = None,  # the test fold of 5; null: every image
    ) -> None:
        unknown = sorted(set(subsets) - set(SUBSETS))
        if unknown or not subsets:
            raise ConvertError(
                f"converter.subsets must be a non-empty subset of {list(SUBSETS)}, got {subsets}"
            )
        if fold is not None and not 0 <= int(fold) <= 4:
            raise ConvertError(f"converter.fold must be 0..4 or null, got {fold}")
        self.subsets, self.fold = list(subsets), None if fold is None else int(fold)

    def convert(self, src: Path, out: BenchmarkBuilder) -> None:
        place = 0
        for subset in self.subsets:
            root = src / subset
            folders = {
                "t0/": list_images(root / "t0", f"{subset}/t0/ of PCD", (".jpg", ".jpeg", ".png")),
                "t1/": list_images(root / "t1", f"{subset}/t1/ of PCD", (".jpg", ".jpeg", ".png")),
                "mask/": list_images(root / "mask", f"{subset}/mask/ of PCD", (".png", ".bmp")),
            }
            for stem in match_stems(folders, root):
                if not stem.isdigit():
                    raise ConvertError(f"{folders['t0/'][stem]}: unknown file name (expected <index>.jpg)")
                index = int(stem)
                t0, t1, mask = (folders[k][stem] for k in ("t0/", "t1/", "mask/"))
                changed = binary_change(read_label_map(mask), "black").astype(np.int64)
                if self.fold is not None and not in_test_fold(index, self.fold):
                    ref = out.add_image(t0, f"train/{subset}/t0/{t0.name}", "train", "t0", None)
                    query = out.add_image(t1, f"train/{subset}/t1/{t1.name}", "train", "t1", None)
                    out.add_train_pair(query, ref, changed, {1: ("changed", "change")}, mask)
                    continue
                ref = out.add_image(t0, f"map/{subset}/{t0.name}", "map", "t0", place)
                query = out.add_image(t1, f"query/{subset}/{t1.name}", "query", "t1", place)
                out.add_pair(query, ref, aligned=True)
                out.add_changes(query, changed, {1: ("changed", "change")}, mask)
                place += 1
