"""``feature=place_net``: the learned place feature of each crop (``train model=place_net``)."""

from __future__ import annotations

import torch

from lcdicd_zoo.context import LearnedWeights
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.features.learned import LearnedNetworkFeature


class PlaceNetFeature(LearnedNetworkFeature):
    """Crops resized to the network's ``input_size``; feature = :class:`PlaceNet`'s unit vector.

    ``prepare`` takes the weights from ``place_net.checkpoint``, else the model cache for this
    benchmark and config, else trains the network on the train images (unless ``eval.train_missing=false``).
    """

    def __init__(self, model: LearnedWeights) -> None:
        super().__init__(model)
        self.input_size, self.dim = model.input_size, model.feature_dim

    def check_data(self, bench: Benchmark) -> None:
        """What training would need (train images of repeated places, or train pairs): refused before
        any component of the run trains (a given ``checkpoint`` needs nothing)."""
        if not self.model.checkpoint:
            self.model.check_data(bench)

    @torch.no_grad()
    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        return self.loaded_net()(crops)
