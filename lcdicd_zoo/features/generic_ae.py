"""``feature=generic_ae``: the paper's feature, the generic AE's bottleneck of each crop."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, Any

import torch
import torch.nn.functional as F

from lcdicd_zoo.context import LearnedWeights
from lcdicd_zoo.features.learned import LearnedNetworkFeature
from lcdicd_zoo.markers import Len, PositiveInt


class GenericAEFeature(LearnedNetworkFeature):
    """Crops resized to the AE input; feature = flattened bottleneck (L2-normalised if ``normalize``).

    ``prepare`` takes the weights from ``generic_ae.checkpoint``, else the model cache for this
    benchmark and config, else trains the generic AE first (unless ``eval.train_missing=false``).
    ``feature_map``: whole images resized to the AE input, the activations after encoder stages
    ``map_layers`` (1-based; several are resized to the shallowest one's grid and concatenated).
    """

    dim_attr = "feature_dim"  # ConvAutoencoder's name for its bottleneck length

    def __init__(
        self,
        model: LearnedWeights,
        normalize: bool = True,
        map_layers: Annotated[Sequence[PositiveInt], Len(1)] = (2,),  # encoder stages of feature_map
    ) -> None:
        super().__init__(model)
        self.input_size, self.dim = model.input_size, model.feature_dim
        self.normalize = bool(normalize)
        self.map_layers = tuple(int(i) for i in map_layers)
        depth = len(model.module["net"]["channels"])
        if not self.map_layers or any(not 1 <= i <= depth for i in self.map_layers):
            raise ValueError(f"map_layers must name encoder stages 1..{depth}, got {list(self.map_layers)}")
        channels = model.module["net"]["channels"]
        factor = 2 ** len(channels)
        # the flattened bottleneck's (C, h, w) order (ConvAutoencoder.encode): fusion=*_cells reads it
        self.cell_layout = (int(channels[-1]), self.input_size[0] // factor, self.input_size[1] // factor)

    def settings(self) -> dict[str, Any]:
        return {"normalize": self.normalize}

    @torch.no_grad()
    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        return self.loaded_net().encode(crops, normalize=self.normalize)

    @torch.no_grad()
    def feature_map(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, H, W) in [0, 1] -> (B, C, h, w): encoder activations at the AE's input size."""
        net = self.loaded_net()
        x = F.interpolate(images, size=self.input_size, mode="bilinear", align_corners=False, antialias=True)
        maps, stage = [], 0
        for layer in net.encoder:  # conv, norm, ReLU per stage
            x = layer(x)
            if isinstance(layer, torch.nn.ReLU):
                stage += 1
                if stage in self.map_layers:
                    maps.append(x)
                if stage >= max(self.map_layers):
                    break
        size = maps[0].shape[-2:]
        return torch.cat(
            [m if m.shape[-2:] == size else F.interpolate(m, size=size, mode="bilinear") for m in maps], 1
        )
