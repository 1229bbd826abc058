"""``feature=hog``: histograms of oriented gradients (Dalal & Triggs 2005) of each crop, batched in torch.

Per crop (B, 3, h, w) in [0, 1], all crops at once:

1. gradients by the centred ``[-1, 0, 1]`` difference (not halved), 0 on the border rows / columns;
   colour crops keep, per pixel, the channel of largest magnitude (ties: the first); ``grey``
   uses the luminance ``0.299 R + 0.587 G + 0.114 B`` instead;
2. orientation ``θ = atan2(gy, gx)`` in degrees, modulo 180 (unsigned) or 360 (``signed``), in ``bins``
   equal bins; ``interpolation=hard``: bin ``floor(θ / width)`` takes the magnitude;
   ``linear``: the two nearest bin centres share it linearly (circular);
3. cells: ``cell × cell`` pixel tiles from the top-left (a remainder is dropped); each bin is the mean
   of the votes over the cell's pixels;
4. blocks: ``block × block`` cells, stride one cell; each block L2-Hys normalised
   (``v / sqrt(|v|² + ε²)``, clipped at ``clip``, renormalised the same way; ε = 1e-5);
5. the vector: every block in row-major order, each as (cell row, cell column, bin); ``normalize``
   scales the whole vector to unit L2 norm (not part of HOG: it makes NBNN's L2 distances comparable).

With ``interpolation=hard`` and ``normalize=false`` this is ``skimage.feature.hog(crop, orientations=bins,
pixels_per_cell=(cell, cell), cells_per_block=(block, block), block_norm="L2-Hys",
transform_sqrt=False, channel_axis=-1)`` (its gradient, binning, cell mean and block order).
OpenCV's ``HOGDescriptor`` differs: reflected borders, a Gaussian window per block, trilinear votes
(bilinear over the four nearest cells as well as over orientation) and column-major block order;
``linear`` here is only its orientation half.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Literal

import torch
import torch.nn.functional as F

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.markers import Positive, PositiveInt, Size

EPS = 1e-5
LUMA = (0.299, 0.587, 0.114)


def gradients(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(B, C, h, w) -> gy, gx of the same shape: ``x[i+1] - x[i-1]``, 0 on the border rows / columns."""
    gx = F.pad(x[..., :, 2:] - x[..., :, :-2], (1, 1, 0, 0))
    gy = F.pad(x[..., 2:, :] - x[..., :-2, :], (0, 0, 1, 1))
    return gy, gx


def l2_hys(v: torch.Tensor, clip: float) -> torch.Tensor:
    """L2-Hys over the last dimension: L2-normalise, clip at ``clip``, L2-normalise again."""
    v = v / torch.sqrt((v * v).sum(-1, keepdim=True) + EPS**2)
    v = v.clamp(max=clip)
    return v / torch.sqrt((v * v).sum(-1, keepdim=True) + EPS**2)


class HOGFeature(FeatureExtractor):
    """HOG of each crop at ``size`` (module docstring); ``dim = blocks² · block² · bins``."""

    def __init__(
        self,
        size: Size = (64, 64),
        cell: PositiveInt = 8,
        block: PositiveInt = 2,
        bins: PositiveInt = 9,
        signed: bool = False,
        interpolation: Literal["hard", "linear"] = "hard",
        clip: Positive = 0.2,
        grey: bool = False,
        normalize: bool = True,
    ) -> None:
        super().__init__()
        self.input_size = (int(size[0]), int(size[1]))
        self.cell, self.block, self.bins = int(cell), int(block), int(bins)
        self.signed, self.clip, self.grey, self.normalize = (
            bool(signed),
            float(clip),
            bool(grey),
            bool(normalize),
        )
        self.interpolation = interpolation
        self.cells = (self.input_size[0] // self.cell, self.input_size[1] // self.cell)
        self.blocks = (self.cells[0] - self.block + 1, self.cells[1] - self.block + 1)
        if min(self.blocks) < 1:
            raise ValueError(
                f"size {list(self.input_size)} holds {list(self.cells)} cells of {self.cell} px: "
                f"fewer than one block of {self.block} x {self.block} cells"
            )
        self.dim = self.blocks[0] * self.blocks[1] * self.block * self.block * self.bins

    @staticmethod
    def check_settings(settings: Mapping[str, Any], key: str) -> None:
        """Preflight: ``size`` holds at least one block of cells."""
        cells = [int(s) // settings["cell"] for s in settings["size"]]
        if min(cells) < settings["block"]:
            raise ConfigError(
                f"{key}.size: {list(settings['size'])} holds {cells} cells of {settings['cell']} px, fewer "
                f"than one block of {settings['block']} x {settings['block']} cells"
            )

    def fingerprint(self) -> dict[str, Any]:
        return {
            "name": "hog",
            "size": list(self.input_size),
            "cell": self.cell,
            "block": self.block,
            "bins": self.bins,
            "signed": self.signed,
            "interpolation": self.interpolation,
            "clip": self.clip,
            "grey": self.grey,
            "normalize": self.normalize,
        }

    def votes(self, crops: torch.Tensor) -> torch.Tensor:
        """(B, 3, h, w) -> (B, bins, h, w): each pixel's gradient magnitude split over the bins."""
        if self.grey:
            luma = torch.tensor(LUMA, dtype=crops.dtype, device=crops.device).reshape(1, 3, 1, 1)
            crops = (crops * luma).sum(1, keepdim=True)
        gy, gx = gradients(crops)
        mag = torch.sqrt(gx * gx + gy * gy)
        if mag.shape[1] > 1:  # the channel of largest magnitude per pixel (argmax: the first of ties)
            pick = mag.argmax(1, keepdim=True)
            gy, gx, mag = gy.gather(1, pick), gx.gather(1, pick), mag.gather(1, pick)
        span = 360.0 if self.signed else 180.0
        theta = torch.remainder(torch.atan2(gy, gx) * (180.0 / math.pi), span)  # (B, 1, h, w)
        width = span / self.bins
        centres = torch.arange(self.bins, dtype=crops.dtype, device=crops.device).reshape(1, -1, 1, 1)
        if self.interpolation == "hard":
            idx = torch.floor(theta / width).clamp(max=self.bins - 1)
            return mag * (idx == centres).to(mag.dtype)
        d = torch.remainder(
            theta / width - 0.5 - centres, float(self.bins)
        )  # circular distance to each centre
        d = torch.minimum(d, self.bins - d)
        return mag * F.relu(1.0 - d)

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        b = crops.shape[0]
        ch, cw = self.cells
        votes = self.votes(crops)[..., : ch * self.cell, : cw * self.cell]
        cells = F.avg_pool2d(votes, self.cell)  # (B, bins, ch, cw): the mean vote per cell
        by, bx, k = self.blocks[0], self.blocks[1], self.block
        blocks = torch.stack(  # (B, by, bx, k, k, bins): block (i, j) holds cells (i + dy, j + dx)
            [
                torch.stack([cells[:, :, dy : dy + by, dx : dx + bx] for dx in range(k)], -1)
                for dy in range(k)
            ],
            -2,
        ).permute(0, 2, 3, 4, 5, 1)
        v = l2_hys(blocks.reshape(b, by, bx, k * k * self.bins), self.clip).reshape(b, -1)
        return F.normalize(v, dim=1) if self.normalize else v
