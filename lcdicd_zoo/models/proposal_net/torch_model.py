"""``ObjectnessNet``: a small class-agnostic CenterNet-style box detector (plain ``nn.Module``).

An encoder of stride-2 stages, a top-down decoder back to stride ``4`` (upsampling plus 1x1 lateral
connections, as an FPN), and three 1x1-conv heads on that map: the objectness heat map (one logit
per cell, "an object's centre is here"), the box size (log width and log height in output cells) and
the centre's sub-cell offset (Zhou et al. 2019, "Objects as Points", with one class). Images are
resized to ``input_size`` by the caller; :func:`decode` turns the heads into boxes in input pixels.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Annotated, NamedTuple

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from lcdicd_zoo.markers import Channels, Len, Size
from lcdicd_zoo.models.stages import StrideTwoStages

OUTPUT_STRIDE = 4  # the heads' map is the input at 1/4 (two encoder stages up from the deepest)


class Heads(NamedTuple):
    heat: Tensor  # (B, 1, h, w) objectness logits
    size: Tensor  # (B, 2, h, w) log(width), log(height) in output cells
    offset: Tensor  # (B, 2, h, w) the centre's offset inside its cell, in cells


def _conv(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True)
    )


class ObjectnessNet(StrideTwoStages, nn.Module):
    """CenterNet with one class on a small CNN; ``input_size`` (H, W) must be divisible by
    ``2 ** len(channels)``."""

    def __init__(
        self,
        channels: Annotated[Sequence[Channels], Len(2)] = (16, 32, 64, 96),  # >= 2 stages: output stride 4
        head_channels: Channels = 32,
        input_size: Size = (240, 320),
    ) -> None:
        super().__init__()
        self.channels = [int(c) for c in channels]
        if len(self.channels) < 2:
            raise ValueError(f"channels: need at least 2 stages (output stride 4), got {self.channels}")
        self.input_size = (int(input_size[0]), int(input_size[1]))
        div = 2 ** len(self.channels)
        if self.input_size[0] % div or self.input_size[1] % div:
            raise ValueError(f"input_size {list(self.input_size)} must be divisible by {div}")
        stages, cin = [], 3
        for c in self.channels:  # each stage halves the resolution
            stages.append(nn.Sequential(_conv(cin, c, 2), _conv(c, c)))
            cin = c
        self.stages = nn.ModuleList(stages)
        hc = int(head_channels)
        # laterals from stride 4 up to the deepest stage; the top-down path stops at stride 4
        self.laterals = nn.ModuleList(nn.Conv2d(c, hc, 1) for c in self.channels[1:])
        self.smooth = _conv(hc, hc)
        self.heat = nn.Conv2d(hc, 1, 1)
        self.size = nn.Conv2d(hc, 2, 1)
        self.offset = nn.Conv2d(hc, 2, 1)
        nn.init.constant_(
            self.heat.bias, -2.19
        )  # sigmoid = 0.1: CenterNet's prior, a stable focal loss start

    def forward(self, x: Tensor) -> Heads:
        feats = []
        for stage in self.stages:
            x = stage(x)
            feats.append(x)
        top = self.laterals[-1](feats[-1])
        for lateral, f in zip(reversed(self.laterals[:-1]), reversed(feats[1:-1]), strict=True):
            top = F.interpolate(top, size=f.shape[-2:], mode="nearest") + lateral(f)
        y = self.smooth(top)
        return Heads(self.heat(y), self.size(y), self.offset(y))

    def detect(self, x: Tensor, k: int) -> tuple[Tensor, Tensor]:
        """The ``k`` best boxes and scores of the one image ``x`` (1, 3, h, w) (:func:`decode`)."""
        return decode(self(x), 0, k)


def peaks(heat_logits: Tensor, k: int) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """The ``k`` best local maxima (3x3) of one (1, h, w) heat map: (scores, batch-free rows, cols,
    flat indices), best first (ties: lower flat index first)."""
    heat = heat_logits.sigmoid()
    keep = F.max_pool2d(heat[None], 3, 1, 1)[0] == heat
    flat = (heat * keep).flatten()
    k = min(int(k), flat.numel())
    # a stable sort, not topk: equal scores keep their order on every platform
    order = torch.sort(flat, descending=True, stable=True).indices[:k]
    w = heat.shape[-1]
    return flat[order], order // w, order % w, order


def decode(heads: Heads, index: int, k: int) -> tuple[Tensor, Tensor]:
    """Image ``index``'s ``k`` best peaks as (k, 4) XYXY boxes in input pixels and their scores."""
    scores, rows, cols, flat = peaks(heads.heat[index], k)
    size = heads.size[index].flatten(1)[:, flat].clamp(max=8.0).exp()  # (2, k) cells; exp(8) covers any image
    off = heads.offset[index].flatten(1)[:, flat]
    cx, cy = cols.to(size.dtype) + off[0], rows.to(size.dtype) + off[1]
    boxes = torch.stack([cx - size[0] / 2, cy - size[1] / 2, cx + size[0] / 2, cy + size[1] / 2], dim=1)
    return boxes * OUTPUT_STRIDE, scores
