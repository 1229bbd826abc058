"""The AE baseline as the zoo's method ``ae_baseline`` (the protocol's detector interface)."""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.methods.base import ChangeDetector, Prediction, PrepareContext, Query
from lcdicd_zoo.methods.registry import METHODS
from lcdicd_zoo.models.ae_baseline.clustering import describe
from lcdicd_zoo.models.ae_baseline.lightning_model import ClusteredAEBaseline
from lcdicd_zoo.models.ae_baseline.train import find_or_train_ae_baseline
from lcdicd_zoo.models.generic_ae.lightning_model import load_network
from lcdicd_zoo.models.generic_ae.train import find_or_train_generic_ae

log = logging.getLogger(__name__)

SELECTIONS = ("auto", "gt_reference", "nearest_centroid")


@METHODS.register("ae_baseline")
class AEBaselineDetector(ChangeDetector):
    """Per-pixel reconstruction error of the AE of the query's cluster (DESIGN.md §3.8).

    ``selection``: ``gt_reference`` (the GT reference's cluster: the paper's Table A setting; needs
    the gt_viewpoint setting), ``nearest_centroid`` (the query's own nearest cluster centre; no GT),
    or ``auto`` (gt_reference when the query comes with its GT reference, else nearest_centroid).
    """

    name = "ae_baseline"
    retrieves = False

    def __init__(
        self,
        config: Mapping[str, Any],
        trainer: Mapping[str, Any],
        generic_ae: Mapping[str, Any] | None = None,
        selection: str = "auto",
    ) -> None:
        if selection not in SELECTIONS:
            raise ConfigError(f"method.ae_baseline.selection must be one of {SELECTIONS}, got {selection!r}")
        self.cfg, self.trainer_cfg = to_plain(config), to_plain(trainer)
        self.generic_ae_cfg = to_plain(generic_ae) if generic_ae is not None else None
        self.selection = selection
        self.model: ClusteredAEBaseline | None = None
        self.descriptor_net = None

    def prepare(self, bench: Benchmark, context: PrepareContext) -> None:
        work = context.work_dir or Path("ae_baseline_training")
        weights = None
        if self.cfg["descriptor"]["kind"] == "generic_ae":
            if self.generic_ae_cfg is None:
                raise ConfigError("ae_baseline.descriptor.kind=generic_ae needs the generic_ae config")
            weights = find_or_train_generic_ae(
                bench,
                self.generic_ae_cfg,
                self.trainer_cfg,
                context.seed,
                train_missing=context.train_missing,
                work_dir=work / "generic_ae",
            )
            self.descriptor_net = load_network(weights)
        folder = find_or_train_ae_baseline(
            bench,
            self.cfg,
            self.trainer_cfg,
            context.seed,
            train_missing=context.train_missing,
            work_dir=work,
            generic_ae_weights=weights,
        )
        self.model = ClusteredAEBaseline.from_folder(folder).to(context.device)
        self.device = context.device
        log.info("ae_baseline: %d AEs from %s", len(self.model.net), folder)

    def _ae_index(self, query: Query) -> int:
        mode = self.selection
        if mode == "auto":
            mode = "gt_reference" if query.gt_reference_id is not None else "nearest_centroid"
        if mode == "gt_reference":
            if query.gt_reference_id is None:
                raise ConfigError(
                    "method.ae_baseline.selection=gt_reference needs the GT reference: use "
                    "eval.setting=gt_viewpoint or selection=nearest_centroid / auto"
                )
            return self.model.ae_of_image[int(query.gt_reference_id)]
        d = self.cfg["descriptor"]
        # descriptors are computed on uint8 RGB, as k-means saw the map images
        image_np = (query.image.permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
        desc = describe([image_np], d["kind"], d["size"], self.descriptor_net)[0]
        return self.model.ae_for_descriptor(desc)

    def predict(self, query: Query) -> Prediction:
        if self.model is None:
            raise RuntimeError("prepare() first")
        t0 = time.perf_counter()
        ae = self._ae_index(query)
        t1 = time.perf_counter()
        loc = self.model.loc(query.image.to(self.device), ae).cpu()
        t2 = time.perf_counter()
        return Prediction(loc=loc, timings={"select_ae": t1 - t0, "reconstruct": t2 - t1})


__all__ = ["AEBaselineDetector"]
