"""PCA-k-means change detection (Celik 2009) on a difference image, with a soft score (architecture §6.8).

1. The difference image ``d`` (H, W) is cut into non-overlapping ``h × h`` blocks (those wholly inside
   the mask); PCA of the mean-centred blocks gives the ``S`` leading eigenvectors.
2. Every pixel's ``h × h`` neighbourhood (edge pixels replicated) minus the block mean, projected on
   them, is its feature vector.
3. k-means with k = 2 (Lloyd), started from the split "neighbourhood mean of ``d`` above the image's
   mean of ``d``", fitted on the covered pixels; the cluster with the larger mean ``d`` is "change".
4. Soft score ``s = |v − c_u| / (|v − c_u| + |v − c_c|)`` (distances to the unchanged and changed
   centres): 0.5 on the boundary, above 0.5 = changed; 0.5 everywhere when the clusters coincide.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor


def block_eigenvectors(
    d: Tensor, block: int, n_components: int, mask: Tensor | None = None
) -> tuple[Tensor, Tensor]:
    """(mean (h²,), eigenvectors (h², S), leading first) of the non-overlapping blocks of ``d``."""
    h, w = d.shape
    hb, wb = h // block, w // block
    if hb == 0 or wb == 0:
        raise ValueError(f"block {block} is larger than the {h}x{w} image")
    tiles = (
        d[: hb * block, : wb * block]
        .reshape(hb, block, wb, block)
        .permute(0, 2, 1, 3)
        .reshape(-1, block * block)
    )
    if mask is not None:
        inside = mask[: hb * block, : wb * block].reshape(hb, block, wb, block).permute(0, 2, 1, 3)
        keep = inside.reshape(-1, block * block).all(dim=1)
        tiles = tiles[keep] if bool(keep.any()) else tiles
    tiles = tiles.to(torch.float64)
    mean = tiles.mean(dim=0)
    centred = tiles - mean
    cov = centred.T @ centred / max(tiles.shape[0], 1)
    _, vectors = torch.linalg.eigh(cov)  # ascending eigenvalues
    return mean, vectors.flip(1)[:, :n_components]


def neighbourhoods(d: Tensor, block: int) -> Tensor:
    """(H·W, h²) the ``h × h`` neighbourhood of every pixel, row-major, edges replicated.

    For even ``h`` the neighbourhood of pixel (v, u) spans rows ``v − h/2 .. v + h/2 − 1``.
    """
    lo = block // 2
    hi = block - 1 - lo
    padded = F.pad(d[None, None].to(torch.float64), (lo, hi, lo, hi), mode="replicate")
    return F.unfold(padded, block)[0].T  # (H*W, h*h)


def two_means(features: Tensor, labels: Tensor, iterations: int = 30) -> tuple[Tensor, Tensor]:
    """Lloyd's k-means with k = 2 from initial ``labels`` (bool): (centres (2, S), labels (N,) long).

    An empty cluster keeps its previous centre (the whole set's mean at start); ties go to cluster 0.
    """
    lab = labels.long()
    overall = features.mean(dim=0)
    centres = torch.stack([overall, overall])
    for _ in range(iterations):
        new = centres.clone()
        for k in (0, 1):  # two clusters, not a loop over pixels
            sel = lab == k
            if bool(sel.any()):
                new[k] = features[sel].mean(dim=0)
        dist = torch.cdist(features, new)
        nxt = (dist[:, 1] < dist[:, 0]).long()
        centres = new
        if torch.equal(nxt, lab):
            break
        lab = nxt
    return centres, lab


def pca_kmeans_score(
    d: Tensor, mask: Tensor | None = None, block: int = 5, n_components: int = 3, iterations: int = 30
) -> Tensor:
    """Celik's PCA-k-means on the difference image ``d`` (H, W) -> soft change score (H, W) in [0, 1]."""
    h, w = d.shape
    m = torch.ones_like(d, dtype=torch.bool) if mask is None else mask.bool()
    if not bool(m.any()):
        return torch.full_like(d, 0.5)
    mean, vectors = block_eigenvectors(d, block, n_components, m)
    around = neighbourhoods(d, block)  # (H*W, h*h)
    feats = (around - mean) @ vectors  # (H*W, S)
    local = around.mean(dim=1)  # neighbourhood mean of d
    covered = m.reshape(-1)
    init = local[covered] > d.to(torch.float64)[m].mean()
    centres, labels = two_means(feats[covered], init, iterations)
    dd = d.to(torch.float64)[m]
    means = [dd[labels == k].mean() if bool((labels == k).any()) else dd.new_tensor(-1.0) for k in (0, 1)]
    changed = 1 if means[1] > means[0] else 0
    dist = torch.cdist(feats, centres)  # (H*W, 2)
    du, dc = dist[:, 1 - changed], dist[:, changed]
    total = du + dc
    score = torch.where(total > 0, du / total.clamp_min(1e-300), torch.full_like(total, 0.5))
    return score.reshape(h, w).to(d.dtype)
