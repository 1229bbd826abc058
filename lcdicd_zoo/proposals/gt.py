"""``proposal=gt``: an oracle — the image's annotated boxes plus grid5. It reads the ground truth, so
it is a ceiling for better proposals, not a method (``predict`` refuses it).

A query gets its annotated changed objects' boxes (COCO ``[x, y, w, h]`` -> XYXY) after grid5's six
(box 0 the full image); a map image gets its own annotations likewise, and format-v1 map images have
none, so in practice the map is grid5. Without annotations (the online map, ``predict``) it is grid5.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from torch import Tensor

from lcdicd_zoo.proposals.base import as_boxes, grid5_rows


@dataclass(frozen=True)
class GTProposals:
    """grid5 plus the image's annotated boxes, in annotation order."""

    reads_image: ClassVar[bool] = True  # the boxes depend on the image's annotations
    reads_ground_truth: ClassVar[bool] = True

    def boxes(self, image: Tensor, annotations: Sequence[Any] | None = None) -> Tensor:
        h, w = int(image.shape[-2]), int(image.shape[-1])
        rows = grid5_rows(w, h)
        for a in annotations or ():
            x, y, bw, bh = (float(v) for v in a.bbox)
            rows.append([x, y, x + bw, y + bh])
        return as_boxes(rows)
