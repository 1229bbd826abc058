"""``feature=colour_hist``: a colour histogram of each crop (joint or per channel), batched in torch.

Colour spaces, each channel mapped to [0, 1]:

- ``hsv``: ``V = max``, ``S = (max - min) / max`` (0 where ``max = 0``), ``H`` the hue as a fraction
  of 360° (0 where ``max = min``; ties of the maximum resolved R, then G, then B, as ``colorsys``);
  hue is circular. Pixels without saturation keep their (meaningless) hue 0: they vote like any other.
- ``opponent``: ``O1 = (R - G)/√2``, ``O2 = (R + G - 2B)/√6``, ``O3 = (R + G + B)/√3``, each shifted and
  scaled from its range (``±1/√2``, ``±2/√6``, ``[0, √3]``) to [0, 1] (van de Sande et al. 2010).
- ``rgb``: the crop as it is.

Binning of a channel value ``x`` into ``n`` equal bins of [0, 1]: ``hard``: bin ``min(floor(x n), n - 1)``
takes the vote; ``soft``: the two nearest bin centres ``(i + 0.5) / n`` share it linearly (a
triangular kernel one bin wide; beyond the first / last centre all goes to the edge bin, except for
hue, which wraps around). ``joint``: one histogram over the ``Π n_c`` bin triples (a pixel's weight is
the product of its channels' weights); ``per_channel``: the ``Σ n_c`` channel histograms concatenated.
The histogram is then L1-normalised (sums to 1) or L2-normalised (unit norm), per crop.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, Any, Literal

import torch
import torch.nn.functional as F

from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.markers import Len, PositiveInt, Size

SPACES = ("hsv", "opponent", "rgb")


def rgb_to_hsv(x: torch.Tensor) -> torch.Tensor:
    """(B, 3, ...) RGB in [0, 1] -> HSV in [0, 1] (hue a fraction of 360°), as ``colorsys.rgb_to_hsv``."""
    r, g, b = x.unbind(1)
    v, _ = x.max(1)
    c = v - x.min(1).values
    safe = torch.where(c > 0, c, torch.ones_like(c))
    h = torch.where(
        v == r,
        torch.remainder((g - b) / safe, 6.0),
        torch.where(v == g, (b - r) / safe + 2.0, (r - g) / safe + 4.0),
    )
    h = torch.where(c > 0, h / 6.0, torch.zeros_like(h))
    s = torch.where(v > 0, c / torch.where(v > 0, v, torch.ones_like(v)), torch.zeros_like(v))
    return torch.stack([h, s, v], 1)


def rgb_to_opponent(x: torch.Tensor) -> torch.Tensor:
    """(B, 3, ...) RGB in [0, 1] -> the opponent channels O1, O2, O3, each scaled to [0, 1]."""
    r, g, b = x.unbind(1)
    o1 = (r - g) / 2 + 0.5  # (O1 + 1/√2) / (2/√2)
    o2 = (r + g - 2 * b) / 4 + 0.5  # (O2 + 2/√6) / (4/√6)
    o3 = (r + g + b) / 3  # O3 / √3
    return torch.stack([o1, o2, o3], 1)


def bin_weights(x: torch.Tensor, n: int, soft: bool, circular: bool) -> torch.Tensor:
    """(...,) values in [0, 1] -> (..., n) each value's weight per bin (each row sums to 1)."""
    centres = torch.arange(n, dtype=x.dtype, device=x.device)
    if not soft:
        idx = torch.floor(x * n).clamp(0, n - 1)
        return (idx.unsqueeze(-1) == centres).to(x.dtype)
    t = x.unsqueeze(-1) * n - 0.5  # position in bin-centre units
    if circular:
        d = torch.remainder(t - centres, float(n))
        d = torch.minimum(d, n - d)
    else:
        d = (t.clamp(0, n - 1) - centres).abs()
    return F.relu(1.0 - d)


class ColourHistogram(FeatureExtractor):
    """A ``space`` histogram of each crop at ``size`` with ``bins`` per channel (module docstring)."""

    def __init__(
        self,
        size: Size = (32, 32),
        space: Literal["hsv", "opponent", "rgb"] = "hsv",
        bins: Annotated[Sequence[PositiveInt], Len(3, 3)] = (8, 4, 4),  # one count per channel
        mode: Literal["joint", "per_channel"] = "joint",
        binning: Literal["hard", "soft"] = "soft",
        norm: Literal["l1", "l2"] = "l2",
    ) -> None:
        super().__init__()
        if space not in SPACES:
            raise ValueError(f"space must be one of {SPACES}, got {space!r}")
        if (
            mode not in ("joint", "per_channel")
            or binning not in ("hard", "soft")
            or norm not in ("l1", "l2")
        ):
            raise ValueError(
                f"mode joint|per_channel, binning hard|soft, norm l1|l2; got {mode}, {binning}, {norm}"
            )
        if len(bins) != 3 or min(int(n) for n in bins) < 1:
            raise ValueError(f"bins: three positive counts, one per channel, got {list(bins)}")
        self.input_size = (int(size[0]), int(size[1]))
        self.space, self.mode, self.binning, self.norm = space, mode, binning, norm
        self.bins = tuple(int(n) for n in bins)
        self.dim = math.prod(self.bins) if mode == "joint" else sum(self.bins)

    def fingerprint(self) -> dict[str, Any]:
        return {
            "name": "colour_hist",
            "size": list(self.input_size),
            "space": self.space,
            "bins": list(self.bins),
            "mode": self.mode,
            "binning": self.binning,
            "norm": self.norm,
        }

    def channels(self, crops: torch.Tensor) -> torch.Tensor:
        """(B, 3, h, w) RGB -> (B, 3, h·w) the colour space's channels in [0, 1]."""
        x = crops.clamp(0, 1)
        x = rgb_to_hsv(x) if self.space == "hsv" else rgb_to_opponent(x) if self.space == "opponent" else x
        return x.flatten(2).clamp(0, 1)

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        x = self.channels(crops)
        soft = self.binning == "soft"
        w = [bin_weights(x[:, c], n, soft, self.space == "hsv" and c == 0) for c, n in enumerate(self.bins)]
        if self.mode == "per_channel":
            hist = torch.cat([wc.sum(1) for wc in w], 1)
        else:  # Σ_p w0[p, i] w1[p, j] w2[p, k], as one batched product
            b, p = x.shape[0], x.shape[2]
            w01 = (w[0].unsqueeze(-1) * w[1].unsqueeze(-2)).reshape(b, p, -1)
            hist = torch.bmm(w01.transpose(1, 2), w[2]).reshape(b, -1)
        if self.norm == "l1":
            return hist / hist.sum(1, keepdim=True).clamp(min=1e-12)
        return F.normalize(hist, dim=1)
