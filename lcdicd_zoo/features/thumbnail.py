"""``thumbnail``: the crop's own pixels resized small; training-free, the worked example of the contract."""

from __future__ import annotations

from typing import Any

import torch
import torch.nn.functional as F

from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.markers import Size


class ThumbnailFeature(FeatureExtractor):
    """Crops arrive at ``size`` (h, w); the feature is the flattened RGB (or grey) pixels.

    ``zero_mean`` subtracts each vector's mean (robust to global brightness), ``normalize`` scales it
    to unit L2 norm (robust to contrast); both together make L2 distance a correlation distance.
    """

    def __init__(
        self, size: Size = (8, 8), grey: bool = False, zero_mean: bool = True, normalize: bool = True
    ) -> None:
        super().__init__()
        self.input_size = (int(size[0]), int(size[1]))
        self.grey, self.zero_mean, self.normalize = bool(grey), bool(zero_mean), bool(normalize)
        self.dim = self.input_size[0] * self.input_size[1] * (1 if grey else 3)
        self.cell_layout = (1 if grey else 3, *self.input_size)  # the flattened (C, h, w): fusion=*_cells

    def fingerprint(self) -> dict[str, Any]:
        return {
            "name": "thumbnail",
            "size": list(self.input_size),
            "grey": self.grey,
            "zero_mean": self.zero_mean,
            "normalize": self.normalize,
        }

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        x = crops.mean(dim=1, keepdim=True) if self.grey else crops
        v = x.flatten(1)
        if self.zero_mean:
            v = v - v.mean(dim=1, keepdim=True)
        return F.normalize(v, dim=1) if self.normalize else v
