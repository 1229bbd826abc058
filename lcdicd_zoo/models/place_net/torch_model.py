"""``PlaceNet``: the place feature's network, a plain ``nn.Module`` (usable and exportable without Lightning).

One stage per entry of ``channels``: a stride-2 3x3 convolution then a stride-1 3x3 convolution, each
followed by batch normalisation and ReLU; then the whole last map flattened (``pool=flatten``, the
default: it keeps the layout, which told places apart better on the seed-1 benchmark) or GeM pooling
(``(mean max(x, eps)^p)^(1/p)``, ``p`` learned, the place-recognition literature's; more tolerant of
shifts); a linear projection to ``dim``; L2 normalisation. Input: ``(B, 3, h, w)`` crops in [0, 1] at
``input_size``.
"""

from __future__ import annotations

import typing
from typing import Literal

import torch
import torch.nn.functional as F
from torch import nn

from lcdicd_zoo.markers import ChannelList, Dim, Positive, Size
from lcdicd_zoo.models.stages import StrideTwoStages

Pool = Literal["gem", "flatten"]
POOLS = typing.get_args(Pool)


class GeM(nn.Module):
    """Generalised-mean pooling over the spatial axes with a learned exponent ``p``."""

    def __init__(self, p: float = 3.0, eps: float = 1e-6) -> None:
        super().__init__()
        self.p = nn.Parameter(torch.tensor([float(p)]))
        self.eps = eps

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x.clamp(min=self.eps).pow(self.p).mean(dim=(2, 3)).pow(1.0 / self.p)


class PlaceNet(StrideTwoStages, nn.Module):
    def __init__(
        self,
        channels: ChannelList = (16, 32, 64, 128),
        dim: Dim = 128,
        input_size: Size = (64, 64),
        pool: Pool = "flatten",
        p: Positive = 3.0,  # the GeM exponent
    ) -> None:
        super().__init__()
        #: the constructor's arguments, stored with exported weights so they load without this config
        self.init_args = {
            "channels": [int(c) for c in channels],
            "dim": int(dim),
            "input_size": [int(s) for s in input_size],
            "pool": str(pool),
            "p": float(p),
        }
        if pool not in POOLS:
            raise ValueError(f"pool must be one of {POOLS}, got {pool!r}")
        self.input_size = (int(input_size[0]), int(input_size[1]))
        self.dim = int(dim)
        factor = 2 ** len(channels)
        if self.input_size[0] % factor or self.input_size[1] % factor:
            raise ValueError(f"input_size {self.input_size} must be divisible by 2**len(channels) = {factor}")
        layers: list[nn.Module] = []
        prev = 3
        for c in (int(c) for c in channels):
            for stride, cin in ((2, prev), (1, c)):
                layers += [nn.Conv2d(cin, c, 3, stride=stride, padding=1, bias=False), nn.BatchNorm2d(c)]
                layers.append(nn.ReLU(inplace=True))
            prev = c
        self.body = nn.Sequential(*layers)
        self.pool = GeM(p) if pool == "gem" else nn.Flatten(1)
        grid = (self.input_size[0] // factor) * (self.input_size[1] // factor)
        self.head = nn.Linear(prev if pool == "gem" else prev * grid, self.dim)

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        """(B, 3, h, w) in [0, 1] -> (B, dim) unit vectors."""
        if crops.dim() != 4 or crops.shape[1] != 3 or tuple(crops.shape[-2:]) != self.input_size:
            raise ValueError(
                f"expected crops (B, 3, {self.input_size[0]}, {self.input_size[1]}), got {tuple(crops.shape)}"
            )
        # centred input: the network sees contrast, not the absolute level a season shifts
        return F.normalize(self.head(self.pool(self.body(crops - 0.5))), dim=1)
