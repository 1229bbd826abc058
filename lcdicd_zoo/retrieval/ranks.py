"""Per-part rank values of hypotheses, counted on the one distance matrix (architecture §6.4).

For query part ``j`` all ``M * n`` database entries form one rank list ordered by distance. The rank of
an entry is ``1 + #(entries strictly closer)``, so tied entries share the best position (competition
ranking, "1224"). The rank of part ``j`` against hypothesis ``h`` is ``r[h, j] = min_k r[j, h, k]``;
ranks are monotone in distance, so this is ``1 + #(entries with d[j, :] < min_k d[j, h, k])``.
"""

from __future__ import annotations

import typing
from typing import Literal

import torch
from torch import Tensor

RankMethod = Literal["sort", "count"]
RANK_METHODS = typing.get_args(RankMethod)


def entry_ranks(dist: Tensor) -> Tensor:
    """``(n_q, M, n)`` distances -> ``(n_q, M, n)`` int64 rank ``r_ijk`` of every database entry."""
    n_q = dist.shape[0]
    flat = dist.reshape(n_q, -1)
    ordered = flat.sort(dim=1).values
    return (torch.searchsorted(ordered, flat.contiguous(), side="left") + 1).reshape(dist.shape)


def part_ranks(dist: Tensor, hypotheses: Tensor, method: str = "count") -> Tensor:
    """``(n_q, M, n)`` distances, ``(Y,)`` database row indices -> ``(Y, n_q)`` int64 ranks ``r_ij``.

    ``method="count"`` compares every entry with the Y targets (O(n_q * M * n * Y), fastest for a few
    hypotheses); ``"sort"`` sorts each row once and binary-searches the targets (O(L log L + Y log L)).
    Both give identical results.
    """
    n_q = dist.shape[0]
    flat = dist.reshape(n_q, -1)  # (n_q, L): one rank list per query part
    targets = dist[:, hypotheses.to(torch.long), :].amin(dim=2)  # (n_q, Y): best part of each hypothesis
    if method == "count":
        # (n_q, Y, L) reduced along the contiguous last axis; int32 counts are exact for L < 2^31
        closer = (flat.unsqueeze(1) < targets.unsqueeze(2)).sum(dim=2, dtype=torch.int32).long()
    elif method == "sort":
        closer = torch.searchsorted(flat.sort(dim=1).values, targets.contiguous(), side="left")
    else:
        raise ValueError(f"unknown rank method {method!r}; choose from {RANK_METHODS}")
    return (closer + 1).T.contiguous()
