"""``feature=place_net``: the learned place feature of each crop (``train model=place_net``)."""

from __future__ import annotations

from typing import Any

import torch

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.features.base import FeatureExtractor, file_digest
from lcdicd_zoo.models.place_net.trainable import PlaceNetTrainable
from lcdicd_zoo.training import find_or_fit


class PlaceNetFeature(FeatureExtractor):
    """Crops resized to the network's ``input_size``; feature = :class:`PlaceNet`'s unit vector.

    ``prepare`` takes the weights from ``place_net.checkpoint``, else the model cache for this
    benchmark and config, else trains the network on the train images (unless ``eval.train_missing=false``).
    """

    def __init__(self, model: PlaceNetTrainable) -> None:
        super().__init__()
        self.model = model
        self.input_size, self.dim = model.input_size, model.feature_dim
        self.net = None
        self.weights_digest: str | None = None

    def check_data(self, bench: Benchmark) -> None:
        """What training would need (train images of repeated places, or train pairs): refused before
        any component of the run trains (a given ``checkpoint`` needs nothing)."""
        if not self.model.checkpoint:
            self.model.check_data(bench)

    def prepare(self, bench: Benchmark, context: RunContext) -> None:
        folder = find_or_fit(self.model, bench, context)
        self.net = self.model.load(folder).to(context.device)
        self.weights_digest = file_digest(self.model.weights_file(folder))
        if self.net.input_size != self.input_size or self.net.dim != self.dim:
            raise UserError(
                f"{folder}: network does not match {self.model.name}.module.net in the config (trained "
                f"at input_size {list(self.net.input_size)}, dim {self.net.dim}; the config: "
                f"{list(self.input_size)}, {self.dim})"
            )

    def fingerprint(self) -> dict[str, Any]:
        if self.weights_digest is None:
            raise RuntimeError("prepare() first: the fingerprint includes the weights")
        return {"model": self.model.name, "weights": self.weights_digest}

    @torch.no_grad()
    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        if self.net is None:
            raise RuntimeError("prepare() first: no weights loaded")
        return self.net(crops)
