"""The PatchCore pieces (Roth et al. 2022) over any dense feature map (architecture §6.12).

- :func:`patch_features`: a feature map's locations as patches, each the mean of its ``k × k``
  neighbourhood (PatchCore's local aggregation; the window is truncated at the border).
- :func:`greedy_coreset`: the k-center greedy subset of a patch set (on a seeded random projection):
  start at a seeded random patch, then repeatedly add the patch farthest from the chosen ones.
- :func:`nearest_distance`: each query patch's L2 distance to its nearest bank patch (0 for an empty bank).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor


def patch_features(maps: Tensor, neighbourhood: int = 3) -> Tensor:
    """(B, C, h, w) -> (B, h·w, C): each location's mean feature over its ``k × k`` window (k odd)."""
    if neighbourhood % 2 != 1:
        raise ValueError(f"neighbourhood must be odd, got {neighbourhood}")
    if neighbourhood > 1:
        maps = F.avg_pool2d(
            maps, neighbourhood, stride=1, padding=neighbourhood // 2, count_include_pad=False
        )
    return maps.flatten(2).transpose(1, 2)


def random_projection(dim: int, out_dim: int, seed: int) -> Tensor:
    """A seeded (dim, out_dim) Gaussian matrix scaled by 1/sqrt(out_dim) (Johnson–Lindenstrauss)."""
    gen = torch.Generator().manual_seed(seed)
    return torch.randn(dim, out_dim, generator=gen) / out_dim**0.5


def greedy_coreset(
    x: Tensor, k: int, projection_dim: int | None = 128, seed: int = 0, start: int | None = None
) -> Tensor:
    """Indices (k,) of the k-center greedy coreset of ``x`` (N, C), in the order chosen.

    Squared distances (``|a|² − 2 a·b + |b|²``) are measured after a seeded random projection to
    ``projection_dim`` dimensions when ``C`` is larger (None: no projection). ``k >= N`` returns
    every index, in order; ``k = 0`` none.
    The first index is ``start``, else a seeded random one. Ties go to the lowest index. The loop
    runs over the ``k`` choices; each step is one vectorised update over all ``N`` patches.
    """
    n = x.shape[0]
    if k >= n:
        return torch.arange(n)
    if k <= 0:
        return torch.empty(0, dtype=torch.long)
    z = x.float()
    if projection_dim is not None and z.shape[1] > projection_dim:
        z = z @ random_projection(z.shape[1], projection_dim, seed).to(z.device)
    gen = torch.Generator().manual_seed(seed)
    first = int(torch.randint(n, (1,), generator=gen)) if start is None else int(start)
    chosen = torch.empty(k, dtype=torch.long)
    chosen[0] = first
    sq = z.square().sum(dim=1)

    def sq_dist(i: int) -> Tensor:  # |z - z_i|², one matrix-vector product (no (N, C) temporary)
        return (sq - 2 * (z @ z[i]) + sq[i]).clamp_min_(0)

    nearest = sq_dist(first)
    for i in range(1, k):
        nxt = int(torch.argmax(nearest))
        chosen[i] = nxt
        nearest = torch.minimum(nearest, sq_dist(nxt))
    return chosen


def nearest_distance(queries: Tensor, bank: Tensor, chunk: int = 4096) -> Tensor:
    """(P,) L2 distance of each query patch (P, C) to its nearest bank patch (K, C); zeros when K = 0.

    The nearest bank patch is found with one matrix product per ``chunk`` query patches
    (``|b|² − 2 q·b``), then its distance is recomputed exactly as ``|q − b|``; only at near-ties
    (float rounding of the product) can a patch get the second-nearest's distance.
    """
    if bank.shape[0] == 0:
        return torch.zeros(queries.shape[0], dtype=queries.dtype, device=queries.device)
    bank_sq = bank.square().sum(dim=1)
    out = []
    for q in queries.split(chunk):  # chunks of query patches, each one matrix product
        nearest = torch.addmm(bank_sq[None, :], q, bank.T, alpha=-2).argmin(dim=1)
        out.append((q - bank[nearest]).norm(dim=1))
    return torch.cat(out)
