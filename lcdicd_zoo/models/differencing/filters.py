"""Gaussian smoothing restricted to a mask, and per-image colour normalisation (docs/architecture.md §6.8).

Every filter here is a normalised convolution: ``G(x · m) / G(m)`` with zero padding, so the window
is truncated at the image border and at the edge of the mask and its weights renormalised over the
pixels it still covers. Where ``G(m) = 0`` (no covered pixel under the window) the result is 0.
"""

from __future__ import annotations

import math
from functools import lru_cache

import torch
from torch import Tensor


def gaussian_kernel1d(sigma: float, radius: int | None = None) -> Tensor:
    """The 1-D Gaussian ``exp(-x² / 2σ²)`` on ``x = -radius .. radius``, summing to 1.

    ``radius`` defaults to ``ceil(3σ)``; ``σ = 0`` gives the identity kernel ``[1]``.
    """
    if sigma < 0:
        raise ValueError(f"sigma must be >= 0, got {sigma}")
    if sigma == 0:
        return torch.ones(1, dtype=torch.float64)
    r = int(math.ceil(3 * sigma)) if radius is None else int(radius)
    x = torch.arange(-r, r + 1, dtype=torch.float64)
    k = torch.exp(-(x**2) / (2 * sigma**2))
    return k / k.sum()


def banded(kernel: Tensor, n: int) -> Tensor:
    """(n, n) ``T[i, j] = kernel[j − i + r]`` for ``|j − i| <= r``: a 1-D convolution with zero padding."""
    r = (kernel.numel() - 1) // 2
    offset = torch.arange(n)[None, :] - torch.arange(n)[:, None] + r  # j - i + r
    inside = (offset >= 0) & (offset <= 2 * r)
    return torch.where(inside, kernel[offset.clamp(0, 2 * r)], torch.zeros((), dtype=kernel.dtype))


@lru_cache(maxsize=64)
def _gaussian_band(sigma: float, radius: int | None, n: int) -> Tensor:
    return banded(gaussian_kernel1d(sigma, radius), n)


def masked_blur(x: Tensor, mask: Tensor | None, sigma: float, radius: int | None = None) -> Tensor:
    """``G_σ(x · m) / G_σ(m)`` per channel: a Gaussian mean over the covered pixels of each window.

    ``x`` (C, H, W) or (B, C, H, W); ``mask`` (H, W) bool/float or None (every pixel covered).
    ``σ = 0`` returns ``x`` (0 where uncovered). The separable convolution is two matrix products
    with banded matrices, ``T_H @ x @ T_Wᵀ`` (exact; on a CPU much faster than a depthwise conv).
    """
    h, w = x.shape[-2:]
    th = _gaussian_band(float(sigma), radius, h).to(dtype=x.dtype, device=x.device)
    tw = _gaussian_band(float(sigma), radius, w).to(dtype=x.dtype, device=x.device)
    if mask is None:
        num = th @ x @ tw.T
        den = th.sum(dim=1)[:, None] * tw.sum(dim=1)[None, :]  # G(1): the window's in-image weight
    else:
        m = mask.to(x.dtype)
        num = th @ (x * m) @ tw.T
        den = th @ m @ tw.T
    return torch.where(den > 1e-12, num / den.clamp_min(1e-12), torch.zeros_like(num))


def normalize_colours(image: Tensor, mask: Tensor | None = None, eps: float = 1e-6) -> Tensor:
    """Per-channel ``(x − mean) / std`` over the covered pixels (population std).

    ``image`` (C, H, W). A channel with ``std <= eps`` (constant up to rounding) becomes 0, as do the
    uncovered pixels.
    """
    m = torch.ones(image.shape[-2:], dtype=torch.bool, device=image.device) if mask is None else mask.bool()
    n = m.sum()
    if int(n) == 0:
        return torch.zeros_like(image)
    w = m.to(image.dtype)
    mean = (image * w).sum(dim=(1, 2), keepdim=True) / n
    var = (((image - mean) * w) ** 2).sum(dim=(1, 2), keepdim=True) / n
    std = var.sqrt()
    out = torch.where(std > eps, (image - mean) / std.clamp_min(eps), torch.zeros_like(image))
    return out * w
