"""The differencing maths of §6.8 on a batch: one query against its ``Y`` references at once.

The per-pair functions (:mod:`.filters`, :mod:`.pixel`, :mod:`.ssim`) are the reference; these give
the same maps within float32 rounding (tests/test_differencing_batched.py compares them), for every
reference in one call: the masked Gaussian as OpenCV's separable filter on every plane at once
(``2r + 1`` taps per pixel and axis instead of a banded matrix product's ``H`` and ``W``; torch's
depthwise ``conv2d`` measured slower than the banded product here), the channel norm as a sum of squares, the
colour statistics and Otsu's histogram per (reference, channel) by reductions over the pixels.
A reference ``b``'s mask ``m_b`` (H, W) marks the pixels its warped image covers.
"""

from __future__ import annotations

import cv2
import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor

from lcdicd_zoo.models.differencing.filters import gaussian_kernel1d


def blur(x: Tensor, mask: Tensor | None, sigma: float, radius: int | None = None) -> Tensor:
    """``G_σ(x · m) / G_σ(m)`` per channel of ``x`` (B, C, H, W), ``mask`` (B, H, W) or None: the
    normalised convolution of :func:`~.filters.masked_blur`, zero padding, 0 where ``G(m) = 0``."""
    b, c, h, w = x.shape
    if mask is None:
        num = gaussian_planes(x.reshape(b * c, h, w), sigma, radius).view(b, c, h, w)
        den = gaussian_planes(torch.ones((1, h, w), dtype=x.dtype), sigma, radius).view(1, 1, h, w)
    else:
        m = mask.to(x.dtype)[:, None]  # (B, 1, H, W)
        num = gaussian_planes((x * m).reshape(b * c, h, w), sigma, radius).view(b, c, h, w)
        den = gaussian_planes(m.reshape(b, h, w), sigma, radius).view(b, 1, h, w)
    return torch.where(den > 1e-12, num / den.clamp_min(1e-12), torch.zeros_like(num))


def gaussian_planes(planes: Tensor, sigma: float, radius: int | None = None) -> Tensor:
    """``G_σ * p`` with zero padding for every plane of ``planes`` (N, H, W) (float32 or float64, CPU).

    One OpenCV call: the planes stacked into one tall image with ``r`` zero rows after each, so that
    the vertical pass of one plane reads zeros where it would read the next (= zero padding), and
    ``BORDER_CONSTANT`` at the image's own border.
    """
    n, h, w = planes.shape
    k = (
        gaussian_kernel1d(float(sigma), radius)
        .numpy()
        .astype(np.float32 if planes.dtype == torch.float32 else np.float64)
    )
    r = (k.size - 1) // 2
    if r == 0:
        return planes * float(k[0])
    tall = F.pad(planes.detach().cpu(), (0, 0, 0, r)).reshape(n * (h + r), w).numpy()
    out = cv2.sepFilter2D(tall, -1, k, k, borderType=cv2.BORDER_CONSTANT)
    return torch.from_numpy(out).view(n, h + r, w)[:, :h].to(planes.device)


def normalize_colours(images: Tensor, mask: Tensor | None, eps: float = 1e-6) -> Tensor:
    """Per (image, channel) ``(x − mean) / std`` over the covered pixels (population std), as
    :func:`~.filters.normalize_colours`: ``images`` (B, C, H, W), ``mask`` (B, H, W) or None; a
    channel with ``std <= eps`` and the uncovered pixels become 0."""
    if mask is None:
        mask = torch.ones((images.shape[0], *images.shape[-2:]), dtype=torch.bool, device=images.device)
    w = mask.to(images.dtype)[:, None]  # (B, 1, H, W)
    n = w.sum(dim=(2, 3), keepdim=True)
    mean = (images * w).sum(dim=(2, 3), keepdim=True) / n.clamp_min(1)
    var = (((images - mean) * w) ** 2).sum(dim=(2, 3), keepdim=True) / n.clamp_min(1)
    std = var.sqrt()
    out = torch.where(std > eps, (images - mean) / std.clamp_min(eps), torch.zeros_like(images))
    return out * w  # an image without a covered pixel is 0 everywhere


def channel_norm(x: Tensor) -> Tensor:
    """``|x|₂`` over the channel axis of (B, C, H, W): (B, H, W)."""
    return x.square().sum(dim=1).sqrt()


def _difference(query: Tensor, references: Tensor, mask: Tensor | None, normalize: bool) -> Tensor:
    """``n(q) − n(r_b)`` (B, C, H, W), each normalised over reference ``b``'s covered pixels."""
    q = query.expand_as(references)
    if not normalize:
        return q - references
    return normalize_colours(q, mask) - normalize_colours(references, mask)


def pixel_difference(
    query: Tensor, references: Tensor, mask: Tensor | None, sigma: float = 1.0, normalize: bool = True
) -> Tensor:
    """:func:`~.pixel.pixel_difference` of ``query`` (C, H, W) against each of ``references`` (B, C, H, W)."""
    return channel_norm(blur(_difference(query, references, mask, normalize), mask, sigma))


def change_magnitude(
    query: Tensor, references: Tensor, mask: Tensor | None, normalize: bool = True
) -> Tensor:
    """:func:`~.pixel.change_magnitude` per reference: (B, H, W), 0 where uncovered."""
    out = channel_norm(_difference(query, references, mask, normalize))
    return out if mask is None else out * mask.to(out.dtype)


def otsu_thresholds(values: Tensor, mask: Tensor | None, bins: int = 256) -> Tensor:
    """:func:`~.pixel.otsu_threshold` of each row's covered values: ``values`` (B, N), ``mask``
    (B, N) bool or None -> (B,) float64. A row with no covered value gives 0, a constant one its value."""
    v = values.to(torch.float64)
    m = torch.ones_like(v, dtype=torch.bool) if mask is None else mask.bool()
    inf = torch.tensor(float("inf"), dtype=torch.float64, device=v.device)
    lo = torch.where(m, v, inf).amin(dim=1)
    hi = torch.where(m, v, -inf).amax(dim=1)
    count = m.sum(dim=1)
    width = (hi - lo) / bins
    safe = torch.where(hi > lo, width, torch.ones_like(width))
    idx = ((v - lo[:, None]) / safe[:, None]).floor().clamp(0, bins - 1).long()
    rows = torch.arange(v.shape[0], device=v.device)[:, None]
    flat = (rows * bins + idx)[m]  # one bincount for every row's histogram
    hist = torch.bincount(flat, minlength=v.shape[0] * bins).view(-1, bins).to(torch.float64)
    p = hist / count.clamp_min(1)[:, None]
    centres = lo[:, None] + (torch.arange(bins, dtype=torch.float64, device=v.device) + 0.5) * width[:, None]
    omega = p.cumsum(1)
    mu = (p * centres).cumsum(1)
    between = (mu[:, -1:] * omega - mu) ** 2 / (omega * (1 - omega))
    between = torch.where((omega > 0) & (omega < 1), between, torch.full_like(between, -1.0))
    t = torch.argmax(between, dim=1)  # the first maximum, as the per-image function
    out = lo + (t + 1) * width
    out = torch.where(hi > lo, out, hi)  # constant values: their value
    return torch.where(count > 0, out, torch.zeros_like(out))


def cva_score(
    query: Tensor, references: Tensor, mask: Tensor | None, normalize: bool = True, bins: int = 256
) -> Tensor:
    """:func:`~.pixel.cva_score` per reference: each magnitude map over its own Otsu threshold."""
    rho = change_magnitude(query, references, mask, normalize)
    b = rho.shape[0]
    t = otsu_thresholds(rho.reshape(b, -1), None if mask is None else mask.reshape(b, -1), bins).to(rho.dtype)
    t = t.view(b, 1, 1)
    return torch.where(t > 0, rho / torch.where(t > 0, t, torch.ones_like(t)), torch.zeros_like(rho))


def ssim_change(
    query: Tensor,
    references: Tensor,
    mask: Tensor | None,
    sigma: float = 1.5,
    radius: int = 5,
    data_range: float = 1.0,
    k1: float = 0.01,
    k2: float = 0.03,
) -> Tensor:
    """:func:`~.ssim.ssim_change` (``1 − SSIM``, channel mean) of ``query`` against each reference."""
    x, y = query.expand_as(references), references
    c1, c2 = (k1 * data_range) ** 2, (k2 * data_range) ** 2
    c = x.shape[1]
    moments = torch.cat([x, y, x * x, y * y, x * y], dim=1)  # (B, 5C, H, W): one blur for all five
    mx, my, mxx, myy, mxy = blur(moments, mask, sigma, radius).split(c, dim=1)
    vx, vy, cov = mxx - mx * mx, myy - my * my, mxy - mx * my
    s = ((2 * mx * my + c1) * (2 * cov + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2))
    return 1 - s.mean(dim=1)


def pca_kmeans_score(
    d: Tensor, mask: Tensor | None, block: int = 5, n_components: int = 3, iterations: int = 30
) -> Tensor:
    """:func:`~.pca_kmeans.pca_kmeans_score` of each difference image ``d`` (B, H, W), ``mask``
    (B, H, W) or None, in float64 (the per-pair path's precision): per image, PCA of its wholly
    covered blocks (all blocks when none is), every pixel's neighbourhood projected by one
    convolution with the eigenvectors as kernels, 2-means on its covered pixels (Lloyd; an image stops
    when its labels stop changing), the soft score. Eigenvectors' signs may differ from the per-pair
    path's (a reflection of the feature space: the same clusters and distances)."""
    b, h, w = d.shape
    dd = d.to(torch.float64)
    m = torch.ones_like(dd, dtype=torch.bool) if mask is None else mask.bool()
    hb, wb = h // block, w // block
    if hb == 0 or wb == 0:
        raise ValueError(f"block {block} is larger than the {h}x{w} image")

    # 1. PCA of the non-overlapping blocks, per image
    def tiles_of(x: Tensor) -> Tensor:  # (B, H, W) -> (B, n_blocks, h²)
        x = x[:, : hb * block, : wb * block].reshape(b, hb, block, wb, block).permute(0, 1, 3, 2, 4)
        return x.reshape(b, hb * wb, block * block)

    tiles = tiles_of(dd)
    keep = tiles_of(m).all(dim=2)  # (B, n_blocks)
    keep = torch.where(keep.any(dim=1, keepdim=True), keep, torch.ones_like(keep))
    kw = keep.to(torch.float64)[..., None]
    n = kw.sum(dim=1, keepdim=True).clamp_min(1)
    mean = (tiles * kw).sum(dim=1, keepdim=True) / n  # (B, 1, h²)
    centred = (tiles - mean) * kw
    cov = centred.transpose(1, 2) @ centred / n  # (B, h², h²)
    _, vectors = torch.linalg.eigh(cov)
    vectors = vectors.flip(2)[:, :, :n_components]  # (B, h², S), leading first
    # 2. every pixel's neighbourhood minus the block mean, projected: one convolution per image
    lo, hi = block // 2, block - 1 - block // 2
    padded = F.pad(dd[:, None], (lo, hi, lo, hi), mode="replicate")  # (B, 1, H + h - 1, W + h - 1)
    kernels = vectors.transpose(1, 2).reshape(b * n_components, 1, block, block)
    proj = F.conv2d(padded.reshape(1, b, *padded.shape[-2:]), kernels, groups=b)  # (1, B*S, H, W)
    offset = (mean @ vectors).reshape(b, n_components, 1, 1)  # the block mean, projected
    feats = (proj.reshape(b, n_components, h, w) - offset).reshape(b, n_components, h * w)  # (B, S, HW)
    local = F.avg_pool2d(padded, block, stride=1).reshape(b, h * w)  # neighbourhood mean of d
    cov_px = m.reshape(b, h * w)
    cw = cov_px.to(torch.float64)
    count = cw.sum(dim=1).clamp_min(1)
    d_flat = dd.reshape(b, h * w)
    d_mean = (d_flat * cw).sum(dim=1) / count
    # 3. 2-means on the covered pixels, from "neighbourhood mean above the image's mean"
    lab = (local > d_mean[:, None]) & cov_px  # True = cluster 1
    overall = (feats * cw[:, None]).sum(dim=2) / count[:, None]  # (B, S)
    centres = torch.stack([overall, overall], dim=1)  # (B, 2, S)
    active = torch.ones(b, dtype=torch.bool)

    def dist(c: Tensor, k: int) -> Tensor:  # (B, HW) distance to centre k; a sum over the S components
        out = torch.zeros_like(d_flat)
        for s_ in range(n_components):  # S (3) components, not pixels: each term one (B, HW) operation
            out += (feats[:, s_] - c[:, k, s_, None]).square()
        return out.sqrt()

    def members(labels: Tensor) -> Tensor:  # (B, 2, HW) float: covered pixels of cluster 0 and 1
        return torch.stack([~labels & cov_px, labels & cov_px], dim=1).to(torch.float64)

    for _ in range(iterations):  # Lloyd's iterations (a handful), not a loop over pixels
        ones = members(lab)
        sizes = ones.sum(dim=2)  # (B, 2)
        sums = ones @ feats.transpose(1, 2)  # (B, 2, S)
        new = torch.where(sizes[..., None] > 0, sums / sizes.clamp_min(1)[..., None], centres)
        new = torch.where(active[:, None, None], new, centres)
        nxt = (dist(new, 1) < dist(new, 0)) & cov_px
        centres = new
        same = (nxt == lab).all(dim=1)
        lab = torch.where(active[:, None] & ~same[:, None], nxt, lab)
        active = active & ~same
        if not bool(active.any()):
            break
    # 4. the changed cluster has the larger mean d; the soft score
    ones = members(lab)
    sizes = ones.sum(dim=2)
    means = torch.where(sizes > 0, (ones * d_flat[:, None]).sum(dim=2) / sizes.clamp_min(1), -1.0)
    changed = (means[:, 1] > means[:, 0])[:, None]  # (B, 1)
    d0, d1 = dist(centres, 0), dist(centres, 1)
    dc, du = torch.where(changed, d1, d0), torch.where(changed, d0, d1)
    total = du + dc
    score = torch.where(total > 0, du / total.clamp_min(1e-300), torch.full_like(total, 0.5))
    score = torch.where(cov_px.any(dim=1, keepdim=True), score, torch.full_like(score, 0.5))
    return score.reshape(b, h, w).to(d.dtype)
