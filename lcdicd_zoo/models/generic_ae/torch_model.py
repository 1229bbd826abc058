"""The paper's convolutional autoencoder as a plain ``nn.Module`` (usable and exportable without Lightning).

Encoder: one stride-2 convolution per entry of ``channels`` (paper: 128-64-32-16), each followed by
an optional normalisation layer and ReLU; the decoder mirrors it with stride-2 transposed
convolutions back to the input channels, then a sigmoid. The bottleneck (``channels[-1]`` maps of
``input_size / 2**len(channels)``) flattened is the feature: 16 x 16 x 16 = 4096 values at 256 x 256.
"""

from __future__ import annotations

import typing
from collections.abc import Sequence
from typing import Literal, NamedTuple

import torch
import torch.nn.functional as F
from torch import nn

from lcdicd_zoo.markers import ChannelList, OddInt, PositiveInt, Size
from lcdicd_zoo.models.stages import StrideTwoStages

Norm = Literal["batch", "instance", "group", "none"]
NORMS = typing.get_args(Norm)


class AEOutput(NamedTuple):
    reconstruction: torch.Tensor  # (B, C, H, W) in [0, 1]
    bottleneck: torch.Tensor  # (B, channels[-1], H / 2**depth, W / 2**depth)


def _norm(kind: str, channels: int) -> nn.Module:
    if kind == "batch":
        return nn.BatchNorm2d(channels)
    if kind == "instance":
        return nn.InstanceNorm2d(channels, affine=True)
    if kind == "group":
        return nn.GroupNorm(min(8, channels), channels)
    if kind == "none":
        return nn.Identity()
    raise ValueError(f"unknown normalisation {kind!r}; expected one of {NORMS}")


class ConvAutoencoder(StrideTwoStages, nn.Module):
    def __init__(
        self,
        in_channels: PositiveInt = 3,
        channels: ChannelList = (128, 64, 32, 16),
        kernel_size: OddInt = 3,
        norm: Norm = "batch",
        input_size: Size = (256, 256),
    ) -> None:
        super().__init__()
        #: the constructor's arguments, stored with exported weights so they load without this config
        self.init_args = {
            "in_channels": int(in_channels),
            "channels": [int(c) for c in channels],
            "kernel_size": int(kernel_size),
            "norm": str(norm),
            "input_size": [int(s) for s in input_size],
        }
        if kernel_size % 2 != 1:
            raise ValueError(f"kernel_size must be odd (symmetric padding), got {kernel_size}")
        self.in_channels, self.channels = in_channels, tuple(int(c) for c in channels)
        self.input_size = (int(input_size[0]), int(input_size[1]))
        factor = 2 ** len(self.channels)
        if self.input_size[0] % factor or self.input_size[1] % factor:
            raise ValueError(f"input_size {self.input_size} must be divisible by 2**len(channels) = {factor}")
        pad = kernel_size // 2
        enc: list[nn.Module] = []
        prev = in_channels
        for c in self.channels:
            enc += [
                nn.Conv2d(prev, c, kernel_size, stride=2, padding=pad),
                _norm(norm, c),
                nn.ReLU(inplace=True),
            ]
            prev = c
        self.encoder = nn.Sequential(*enc)
        dec: list[nn.Module] = []
        outs = [*reversed(self.channels[:-1]), in_channels]
        for i, c in enumerate(outs):
            dec.append(nn.ConvTranspose2d(prev, c, kernel_size, stride=2, padding=pad, output_padding=1))
            if i < len(outs) - 1:
                dec += [_norm(norm, c), nn.ReLU(inplace=True)]
            prev = c
        self.decoder = nn.Sequential(*dec)

    @staticmethod
    def feature_dim_for(channels: Sequence[int], input_size: Sequence[int]) -> int:
        """The flattened bottleneck's length for these settings, without building the network."""
        factor = 2 ** len(channels)
        return int(channels[-1]) * (int(input_size[0]) // factor) * (int(input_size[1]) // factor)

    @property
    def bottleneck_shape(self) -> tuple[int, int, int]:
        factor = 2 ** len(self.channels)
        return (self.channels[-1], self.input_size[0] // factor, self.input_size[1] // factor)

    @property
    def feature_dim(self) -> int:
        return self.feature_dim_for(self.channels, self.input_size)

    def _check(self, x: torch.Tensor) -> None:
        if x.dim() != 4 or x.shape[1] != self.in_channels or tuple(x.shape[-2:]) != self.input_size:
            raise ValueError(
                f"expected input (B, {self.in_channels}, {self.input_size[0]}, {self.input_size[1]}), "
                f"got {tuple(x.shape)}"
            )

    def forward(self, x: torch.Tensor) -> AEOutput:
        self._check(x)
        z = self.encoder(x)
        return AEOutput(torch.sigmoid(self.decoder(z)), z)

    def encode(self, x: torch.Tensor, normalize: bool = False) -> torch.Tensor:
        """(B, C, H, W) in [0, 1] -> (B, feature_dim): the flattened bottleneck (L2-normalised if asked)."""
        self._check(x)
        z = self.encoder(x).flatten(1)
        return F.normalize(z, dim=1) if normalize else z
