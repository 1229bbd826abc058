"""Floor and ceiling of every table: ``random`` (seeded i.i.d. noise) and ``oracle`` (the GT boxes)."""

from __future__ import annotations

import zlib

import torch

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.boxes import box_mask
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.data.masks import segmentation_mask
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.markers import Seed


class RandomDetector(ChangeDetector):
    """LoC = i.i.d. uniform noise, seeded per (seed, query id) so results do not depend on query order."""

    swaps = True  # a map of any image, seeded by its id

    def __init__(self, seed: Seed = 0) -> None:
        self.seed = seed

    def predict(self, query: Query) -> Prediction:
        h, w = query.image.shape[-2:]
        gen = torch.Generator().manual_seed(zlib.crc32(f"{self.seed}:{query.record.id}".encode()))
        return Prediction(loc=torch.rand((h, w), generator=gen))


class OracleDetector(ChangeDetector):
    """LoC = 1 inside the query's annotated changes, 0 elsewhere (reads the ground truth): each
    annotation's segmentation mask where it has one, else its box.

    Pixels inside a box follow the protocol's rule (:mod:`lcdicd_zoo.data.boxes`).
    """

    reads_ground_truth = True

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        self.bench = bench

    def predict(self, query: Query) -> Prediction:
        h, w = query.image.shape[-2:]
        anns = self.bench.annotations_of(query.record.id)
        loc = box_mask(torch.tensor([a.bbox for a in anns if a.segmentation is None]).reshape(-1, 4), h, w)
        for a in anns:  # masks replace their boxes (format 1.1); none in the synthetic benchmarks
            if a.segmentation is not None:
                loc |= torch.from_numpy(segmentation_mask(a.segmentation, h, w))
        return Prediction(loc=loc.float())
