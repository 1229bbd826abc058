"""``method=ae_baseline``: the paper's baseline as a change detector of the protocol."""

from __future__ import annotations

import logging
import time
import typing
from typing import Literal

import numpy as np

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.models.ae_baseline.clustering import describe, nearest_centroid
from lcdicd_zoo.models.ae_baseline.trainable import AEBaselineTrainable, ClusteredAEs
from lcdicd_zoo.training import find_or_fit

log = logging.getLogger(__name__)

Selection = Literal["auto", "gt_reference", "nearest_centroid"]
SELECTIONS = typing.get_args(Selection)


class AEBaselineDetector(ChangeDetector):
    """Per-pixel reconstruction error of the AE of the query's cluster (docs/architecture.md §6.7).

    ``selection``: ``gt_reference`` (the GT reference's cluster: the paper's Table A setting; needs
    the gt_viewpoint setting), ``nearest_centroid`` (the query's own nearest cluster centre over every
    group; no GT), or ``auto`` (gt_reference when the query comes with its GT reference, else
    nearest_centroid).
    """

    retrieves = False

    def __init__(self, model: AEBaselineTrainable, selection: Selection = "auto") -> None:
        if selection not in SELECTIONS:
            raise ConfigError(f"method.ae_baseline.selection must be one of {SELECTIONS}, got {selection!r}")
        self.model, self.selection = model, selection
        self.aes: ClusteredAEs | None = None
        self.descriptor_net = None

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        self.model.map_groups(bench)  # k against the map before any model trains
        self.descriptor_net = self.model.descriptor_net(bench, context)
        self.aes = ClusteredAEs(find_or_fit(self.model, bench, context))
        self.aes.net.to(context.device)
        self.device = context.device
        log.info("%s: %d AEs from %s", self.model.name, len(self.aes.net), self.aes.folder)

    def ae_index(self, query: Query) -> int:
        mode = self.selection
        if mode == "auto":
            mode = "gt_reference" if query.gt_reference_id is not None else "nearest_centroid"
        if mode == "gt_reference":
            if query.gt_reference_id is None:
                raise ConfigError(
                    "method.ae_baseline.selection=gt_reference needs the GT reference: use "
                    "eval.setting=gt_viewpoint or selection=nearest_centroid / auto"
                )
            return self.aes.ae_of_image[int(query.gt_reference_id)]
        d = self.model.descriptor
        # descriptors are computed on uint8 RGB, as k-means saw the map images
        image_np = (query.image.permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
        return nearest_centroid(
            describe([image_np], d["kind"], d["size"], self.descriptor_net)[0], self.aes.centroids
        )

    def predict(self, query: Query) -> Prediction:
        if self.aes is None:
            raise RuntimeError("prepare() first")
        t0 = time.perf_counter()
        ae = self.ae_index(query)
        t1 = time.perf_counter()
        loc = self.aes.net.loc(query.image.to(self.device), ae).cpu()
        t2 = time.perf_counter()
        return Prediction(loc=loc, timings={"select_ae": t1 - t0, "reconstruct": t2 - t1})
