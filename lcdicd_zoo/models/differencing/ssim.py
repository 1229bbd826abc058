"""Local SSIM (Wang et al. 2004) as a change map: ``1 − SSIM`` (docs/architecture.md §6.8).

Local means, variances and covariance are Gaussian-weighted (σ = 1.5, 11 × 11 window) with the
window truncated and renormalised at the image border and the mask edge (:func:`~.filters.masked_blur`);
``C1 = (0.01 L)²``, ``C2 = (0.03 L)²`` with ``L`` the dynamic range (1 for images in [0, 1]). The map
is averaged over the colour channels.
"""

from __future__ import annotations

import torch
from torch import Tensor

from lcdicd_zoo.models.differencing.filters import masked_blur


def ssim_map(
    x: Tensor,
    y: Tensor,
    mask: Tensor | None = None,
    sigma: float = 1.5,
    radius: int = 5,
    data_range: float = 1.0,
    k1: float = 0.01,
    k2: float = 0.03,
) -> Tensor:
    """Per-pixel SSIM of two (C, H, W) images, averaged over channels: (H, W), 1 where they are equal."""
    if x.shape != y.shape or x.ndim != 3:
        raise ValueError(f"need two (C, H, W) images of one size, got {tuple(x.shape)}, {tuple(y.shape)}")
    c1, c2 = (k1 * data_range) ** 2, (k2 * data_range) ** 2
    moments = torch.cat([x, y, x * x, y * y, x * y])  # (5C, H, W): one blur for all five
    mx, my, mxx, myy, mxy = masked_blur(moments, mask, sigma, radius).unflatten(0, (5, x.shape[0]))
    vx, vy, cov = mxx - mx * mx, myy - my * my, mxy - mx * my
    s = ((2 * mx * my + c1) * (2 * cov + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2))
    return s.mean(dim=0)


def ssim_change(x: Tensor, y: Tensor, mask: Tensor | None = None, **kwargs: float) -> Tensor:
    """``1 − SSIM`` per pixel (in [0, 2]; 0 where the two images agree locally)."""
    return 1 - ssim_map(x, y, mask, **kwargs)
