"""Per-pixel differencing of a query and a reference of the same size (docs/architecture.md §6.8).

- :func:`pixel_difference`: colour-normalise each image, Gaussian-smooth, channel L2 of the difference.
- :func:`change_magnitude`: the change vector analysis (CVA) magnitude ``|n(q) − n(r)|``, unsmoothed.
- :func:`otsu_threshold`: Otsu's automatic threshold of a magnitude map; :func:`cva_score` divides
  the magnitude by it, so 1 is the automatic change / no-change boundary of each image and maps of
  different queries compare without a threshold.
"""

from __future__ import annotations

import torch
from torch import Tensor

from lcdicd_zoo.models.differencing.filters import masked_blur, normalize_colours


def _prepare(query: Tensor, reference: Tensor, mask: Tensor | None, normalize: bool) -> Tensor:
    if query.shape != reference.shape or query.ndim != 3:
        raise ValueError(
            f"need two (C, H, W) images of one size, got {tuple(query.shape)}, {tuple(reference.shape)}"
        )
    if not normalize:
        return query - reference
    return normalize_colours(query, mask) - normalize_colours(reference, mask)


def pixel_difference(
    query: Tensor, reference: Tensor, mask: Tensor | None = None, sigma: float = 1.0, normalize: bool = True
) -> Tensor:
    """``|G_σ * (n(q) − n(r))|₂`` over channels: (C, H, W) x 2 -> (H, W), 0 where ``mask`` is False.

    ``n`` is the per-image, per-channel standardisation over the covered pixels (``normalize``);
    the smoothing is the masked Gaussian mean of :func:`~.filters.masked_blur` (σ in pixels).
    """
    diff = masked_blur(_prepare(query, reference, mask, normalize), mask, sigma)
    return diff.norm(dim=0)


def change_magnitude(
    query: Tensor, reference: Tensor, mask: Tensor | None = None, normalize: bool = True
) -> Tensor:
    """CVA: the per-pixel length of the change vector of the (normalised) colour channels, (H, W)."""
    out = _prepare(query, reference, mask, normalize).norm(dim=0)
    return out if mask is None else out * mask.to(out.dtype)


def otsu_threshold(values: Tensor, bins: int = 256) -> Tensor:
    """Otsu's threshold of 1-D ``values`` on ``bins`` equal bins over ``[min, max]`` (a 0-d tensor).

    Class 0 is bins ``0..t``; ``t`` maximises the between-class variance ``(μ_T ω₀ − μ₀)² / (ω₀ (1 − ω₀))``
    (the first maximum); the threshold returned is bin ``t``'s upper edge. Constant or empty
    ``values`` return their value (0 when empty).
    """
    v = values.reshape(-1).to(torch.float64)
    if v.numel() == 0:
        return torch.zeros((), dtype=torch.float64)
    lo, hi = v.min(), v.max()
    if hi <= lo:
        return hi
    width = (hi - lo) / bins
    idx = ((v - lo) / width).floor().clamp(0, bins - 1).long()
    p = torch.bincount(idx, minlength=bins).to(torch.float64) / v.numel()
    centres = lo + (torch.arange(bins, dtype=torch.float64) + 0.5) * width
    omega = p.cumsum(0)
    mu = (p * centres).cumsum(0)
    between = (mu[-1] * omega - mu) ** 2 / (omega * (1 - omega))
    between = torch.where((omega > 0) & (omega < 1), between, torch.full_like(between, -1.0))
    t = int(torch.argmax(between))
    return lo + (t + 1) * width


def cva_score(
    query: Tensor, reference: Tensor, mask: Tensor | None = None, normalize: bool = True, bins: int = 256
) -> Tensor:
    """CVA magnitude divided by its Otsu threshold over the covered pixels: > 1 = automatically "changed".

    A magnitude map that is 0 everywhere gives 0 everywhere (the threshold is then 0 and is not divided by).
    """
    rho = change_magnitude(query, reference, mask, normalize)
    covered = rho if mask is None else rho[mask.bool()]
    t = otsu_threshold(covered, bins).to(rho.dtype)
    return rho / t if float(t) > 0 else torch.zeros_like(rho)
