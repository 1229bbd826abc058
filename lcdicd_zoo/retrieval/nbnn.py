"""One distance matrix per query, NBNN image scores from it, the top-Y hypotheses (docs/architecture.md §6.3).

Layout: a query has ``n_q`` part features (row 0 = the full image); the database holds ``M`` images
with ``n`` part slots each, ``(M, n, D)``. Everything downstream of :func:`part_distances` reads its
``(n_q, M, n)`` result; nothing recomputes a distance.
"""

from __future__ import annotations

import typing
from typing import Literal

import torch
from torch import Tensor

#: ``exact``: ``torch.cdist`` on its exact (difference) path. ``mm``: |x|^2 + |y|^2 - 2 x.y with one matmul,
#: ~10x faster on CPU (BLAS) but float32 cancellation leaves ~1e-2 on identical 1024-d vectors (measured),
#: so exact duplicates are not at 0 and near-ties may reorder. cdist's own matmul mode gives the same
#: rounding at ~7x the cost of ``mm`` here (it copies the database), so it is not offered.
Distance = Literal["exact", "mm"]
DISTANCE_METHODS = typing.get_args(Distance)

#: How ``w_opr`` weighs a query's other parts when their number varies (docs/architecture.md §6.3):
#: ``paper_total``: each of the ``n_q - 1`` gets ``w_opr * 5 / (n_q - 1)``, so their total is the paper's
#: ``5 * w_opr`` (1/4 with grid5's five OPRs) whatever the count; ``per_part``: each gets ``w_opr``.
#: Both are ``w_opr`` itself for grid5 (``5 / 5 == 1.0`` exactly).
OprWeighting = Literal["paper_total", "per_part"]
OPR_WEIGHTINGS = typing.get_args(OprWeighting)
PAPER_OPRS = 5  # grid5's other parts: the count the paper's w_opr = 1/20 was set for


def opr_weight(w_opr: float, n_query_parts: int, weighting: str = "per_part") -> float:
    """The NBNN weight of each non-full query part for a query of ``n_query_parts`` parts."""
    if weighting == "per_part" or n_query_parts <= 1:
        return float(w_opr)
    if weighting == "paper_total":
        return float(w_opr) * (PAPER_OPRS / (n_query_parts - 1))
    raise ValueError(f"unknown opr_weighting {weighting!r}; choose from {OPR_WEIGHTINGS}")


def part_distances(
    query_feats: Tensor,
    db_feats: Tensor,
    valid: Tensor | None = None,
    squared: bool = False,
    method: str = "exact",
    db_sq_norms: Tensor | None = None,
) -> Tensor:
    """``(n_q, D)`` x ``(M, n, D)`` -> ``(n_q, M, n)`` L2 distances, one distance computation per query.

    ``squared=True`` gives NBNN's original squared L2 (rank lists do not change, NBNN sums do).
    ``valid`` (M, n) bool marks real part slots of a padded database; padded slots get ``+inf``, so they
    are never a nearest neighbour and never rank ahead of a real entry. ``db_sq_norms`` (M, n): cached
    squared norms for ``method="mm"`` (computed here when None).
    """
    if query_feats.ndim != 2 or db_feats.ndim != 3 or query_feats.shape[1] != db_feats.shape[2]:
        raise ValueError(
            f"need query (n_q, D) and database (M, n, D); got {tuple(query_feats.shape)}, "
            f"{tuple(db_feats.shape)}"
        )
    m, n, dim = db_feats.shape
    flat = db_feats.reshape(m * n, dim)
    if method == "exact":
        d = torch.cdist(query_feats, flat, compute_mode="donot_use_mm_for_euclid_dist")
        if squared:
            d = d.square()
    elif method == "mm":
        sq = db_sq_norms.reshape(1, m * n) if db_sq_norms is not None else flat.square().sum(1)[None]
        d = torch.addmm(query_feats.square().sum(1, keepdim=True) + sq, query_feats, flat.T, alpha=-2)
        d = d.clamp_min_(0) if squared else d.clamp_min_(0).sqrt_()
    else:
        raise ValueError(f"unknown distance method {method!r}; choose from {DISTANCE_METHODS}")
    d = d.reshape(-1, m, n)
    if valid is not None:
        d = d.masked_fill(~valid.to(torch.bool), float("inf"))
    return d


def nbnn_scores(dist: Tensor, w_full: float = 1.0, w_opr: float = 1.0 / 20) -> Tensor:
    """``(n_q, M, n)`` distances -> ``(M,)`` NBNN image distances, lower = more similar.

    ``S(m) = w_full * min_k d[0, m, k] + w_opr * sum_{j>=1} min_k d[j, m, k]``: query part 0 is the full
    image, every query part is matched to its nearest (real) part of image ``m``; ``w_opr`` here is the
    weight of each part (:func:`opr_weight` gives it for a count).
    """
    nearest = dist.amin(dim=2)  # (n_q, M): each query part's nearest-neighbour distance in each image
    return nbnn_from_nearest(nearest, w_full, w_opr)


def nbnn_from_nearest(nearest: Tensor, w_full: float = 1.0, w_opr: float = 1.0 / 20) -> Tensor:
    """``(n_q, M)`` nearest-part distances -> ``(M,)`` NBNN scores (the sum of :func:`nbnn_scores`).

    The float sum's rounding depends on ``M`` (the reduction kernel), so a backend that must reproduce
    :func:`nbnn_scores` bit for bit calls this on a tensor of the same width.
    """
    return w_full * nearest[0] + w_opr * nearest[1:].sum(dim=0)


def top_hypotheses(scores: Tensor, n_hypotheses: int) -> tuple[Tensor, Tensor]:
    """The ``Y`` lowest scores: (database row indices, scores), best first.

    A stable sort, so equal scores keep database order (the earlier row wins); ``Y`` is clamped to ``M``.
    """
    if n_hypotheses < 1:
        raise ValueError(f"n_hypotheses must be >= 1, got {n_hypotheses}")
    values, order = torch.sort(scores, stable=True)
    y = min(n_hypotheses, scores.numel())
    return order[:y], values[:y]
