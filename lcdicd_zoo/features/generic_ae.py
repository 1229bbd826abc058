"""``generic_ae``: the paper's feature — the generic AE's bottleneck of each crop (DESIGN.md §3.2)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.features.base import FEATURES, FeatureExtractor, file_digest
from lcdicd_zoo.models.generic_ae.lightning_model import load_network
from lcdicd_zoo.models.generic_ae.train import find_or_train_generic_ae, network_kwargs


@FEATURES.register("generic_ae")
class GenericAEFeature(FeatureExtractor):
    """Crops resized to the AE input; feature = flattened bottleneck (L2-normalised if ``normalize``).

    ``prepare`` takes the weights from ``generic_ae.checkpoint``, else the model cache for this
    benchmark and config, else trains the generic AE first (unless ``eval.train_missing=false``).
    """

    def __init__(self, generic_ae: Mapping[str, Any], trainer: Mapping[str, Any], normalize: bool = True):
        super().__init__()
        self.ae_cfg, self.trainer_cfg = to_plain(generic_ae), to_plain(trainer)
        net = network_kwargs(self.ae_cfg)
        self.input_size = (int(net["input_size"][0]), int(net["input_size"][1]))
        factor = 2 ** len(net["channels"])
        self.dim = int(net["channels"][-1]) * (self.input_size[0] // factor) * (self.input_size[1] // factor)
        self.normalize = bool(normalize)
        self.net = None
        self.weights: Path | None = None

    def prepare(self, bench: Any, context: Any) -> None:
        work = (context.work_dir or Path("lcdicd_training")) / "generic_ae"
        self.weights = find_or_train_generic_ae(
            bench,
            self.ae_cfg,
            self.trainer_cfg,
            context.seed,
            train_missing=context.train_missing,
            work_dir=work,
        )
        self.net = load_network(self.weights).to(context.device)
        if self.net.input_size != self.input_size or self.net.feature_dim != self.dim:
            raise UserError(f"{self.weights}: network does not match generic_ae.network in the config")

    def fingerprint(self) -> dict[str, Any]:
        if self.weights is None:
            raise RuntimeError("prepare() first: the fingerprint includes the weights")
        return {"name": "generic_ae", "weights": file_digest(self.weights), "normalize": self.normalize}

    @torch.no_grad()
    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        if self.net is None:
            raise RuntimeError("prepare() first: no weights loaded")
        return self.net.encode(crops, normalize=self.normalize)
