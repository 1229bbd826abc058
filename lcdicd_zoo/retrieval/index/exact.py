"""``index=exact``: GEMM distances, chunked over the map, with results identical to ``index=dense``.

A float32 GEMM gives ``d2 = |x|^2 + |f|^2 - 2 x.f`` with rounding error (cancellation); ``torch.cdist``'s
difference path, the reference, has its own. Both are bounded (docs/architecture.md §6.8): for every
pair, ``|d2_gemm - cdist^2| <= tau = c_D (|x|^2 + max |f|^2)`` with ``c_D`` = :func:`gemm_tolerance`
(a worst-case float32 bound, ``5 gamma_{D+4}``, ``gamma_k = k u / (1 - k u)``, ``u = 2^-24``).
The GEMM only decides what the bound makes certain; everything inside the band is recomputed with
``torch.cdist`` on the few entries concerned:

- LCD: each image's NBNN score lies in ``[S_lo, S_hi]`` (the bound pushed through the sqrt, min and
  weighted sum); the images with ``S_lo <=`` the ``Y``-th smallest ``S_hi`` hold the true top-Y, ties
  included; they are rescored with cdist and stably sorted in database order, as the dense path does.
- ICD: an entry is surely closer than a hypothesis's best part (threshold ``t``, from cdist) when
  ``d2 < t^2 - tau``, surely not when ``d2 >= t^2 + tau`` (with a few ulps of slack); the entries in
  between are compared with their cdist distance. Ranks are exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from lcdicd_zoo.markers import Count
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.retrieval.index.base import Found, MapIndex, NBNNWeights
from lcdicd_zoo.retrieval.nbnn import nbnn_from_nearest, nbnn_scores, top_hypotheses

U32 = 2.0**-24  # float32 unit roundoff
SLACK = 16 * U32  # relative slack for the sqrt, squaring and float64 -> float32 casts of the bounds


def gemm_tolerance(dim: int) -> float:
    """``c_D``: ``|d2_gemm - cdist^2| <= c_D (|x|^2 + |f|^2)`` for ``dim``-d float32 vectors."""
    k = (dim + 4) * U32
    return 5 * k / (1 - k)


def _cdist(q: Tensor, f: Tensor, squared: bool) -> Tensor:
    d = torch.cdist(q, f, compute_mode="donot_use_mm_for_euclid_dist")
    return d.square() if squared else d


@dataclass
class _State:
    d2: Tensor  # (n_q, R, n) GEMM squared distances over the searched rows, +inf at padded slots
    tau: Tensor  # (n_q,) the per-part tolerance on d2
    t: Tensor  # (n_q, Y) exact threshold: each hypothesis's best-part distance (cdist, squared if asked)
    rows: Tensor  # (R,) map rows searched, in search order
    query: Tensor  # (n_q, D)
    squared: bool


class ExactIndex(MapIndex):
    """Exact search at GEMM speed; ``chunk_entries`` part features per GEMM bound its temporaries."""

    def __init__(self, chunk_entries: Count = 262144) -> None:
        super().__init__()
        if chunk_entries < 1:
            raise ValueError(f"chunk_entries must be >= 1, got {chunk_entries}")
        self.chunk_entries = int(chunk_entries)
        self._norms: Tensor | None = None  # (M, n) squared norms, kept up to date by add()

    def _added(self, database: FeatureDatabase) -> None:
        n = self._feats.shape[1]  # the map's part slots after add() (padded slots: zero features)
        norms = torch.nn.functional.pad(database.feats.square().sum(dim=2), (0, n - database.num_parts))
        if self._norms is None or self.num_images == database.num_images:  # build(): fresh
            self._norms = norms
            return
        if self._norms.shape[1] < n:  # the map was widened: its padded slots have norm 0
            self._norms = torch.nn.functional.pad(self._norms, (0, n - self._norms.shape[1]))
        old = self.num_images - database.num_images
        if self._norms.shape[0] < self.num_images:  # grow geometrically, as the feature buffers do
            grown = self._norms.new_empty((max(self.num_images, 2 * self._norms.shape[0]), n))
            grown[:old] = self._norms[:old]
            self._norms = grown
        self._norms[old : self.num_images] = norms.to(self._norms.device)

    def _gemm(self, query: Tensor, db: FeatureDatabase, rows: Tensor | None) -> Tensor:
        """(n_q, R, n) GEMM squared distances to the map rows ``rows`` (None: all), chunk by chunk.

        Chunks are slices of the map (no copy); a subset of more than a quarter of the map is cut from
        the whole map's result, a smaller one gathered first.
        """
        gather = rows is not None and 4 * rows.numel() <= db.num_images
        src = rows if gather else None
        total = rows.numel() if gather else db.num_images
        n_q, (_, n, dim) = query.shape[0], db.feats.shape
        out = torch.empty(n_q, total, n, dtype=query.dtype, device=query.device)
        qn = query.square().sum(dim=1, keepdim=True)
        step = max(1, self.chunk_entries // n)
        for s in range(0, total, step):
            e = min(total, s + step)
            feats = db.feats[src[s:e]] if gather else db.feats[s:e]
            norms = self._norms[src[s:e]] if gather else self._norms[s:e]
            d2 = torch.addmm(qn + norms.reshape(1, -1), query, feats.reshape(-1, dim).T, alpha=-2)
            out[:, s:e] = d2.clamp_min_(0).reshape(n_q, -1, n)
        if rows is not None and not gather:
            out = out[:, rows]
        if db.valid is not None:
            valid = db.valid if rows is None else db.valid[rows]
            out.masked_fill_(~valid[None], float("inf"))
        return out

    def _exact(self, query: Tensor, db: FeatureDatabase, rows: Tensor, squared: bool) -> Tensor:
        """(n_q, R', n) cdist distances (the dense path's numbers) to the map rows ``rows``."""
        d = _cdist(query, db.feats[rows].reshape(-1, db.feats.shape[2]), squared)
        d = d.reshape(query.shape[0], rows.numel(), -1)
        if db.valid is not None:
            d = d.masked_fill(~db.valid[rows][None], float("inf"))
        return d

    def lcd(
        self,
        query_feats: Tensor,
        n_hypotheses: int,
        weights: NBNNWeights,
        *,
        allowed_ids: Tensor | None = None,
        hypothesis_ids: Tensor | list[int] | None = None,
    ) -> Found:
        db = self._require()
        dev, n_q = db.feats.device, query_feats.shape[0]
        rows = None if allowed_ids is None else db.rows_of(allowed_ids.to(dev))
        d2 = self._gemm(query_feats, db, rows)
        rows = torch.arange(db.num_images, device=dev) if rows is None else rows
        tau = gemm_tolerance(db.feats.shape[2]) * (
            query_feats.square().sum(dim=1) + self._norms[: db.num_images].max()
        )
        if hypothesis_ids is None:
            near, pos = self._candidates(d2, tau, n_hypotheses, weights)
            exact = self._exact(query_feats, db, rows[pos], weights.squared)
            near[:, pos] = exact.amin(dim=2)  # the dense path's values where they can matter
            scores = nbnn_from_nearest(near, weights.w_full, weights.opr(n_q))[pos]  # the dense path's width
            order, scores = top_hypotheses(scores, n_hypotheses)
            hyp_rows, t = rows[pos[order]], exact[:, order].amin(dim=2)
        else:
            hyp_rows = db.rows_of(hypothesis_ids)
            exact = self._exact(query_feats, db, hyp_rows, weights.squared)
            scores, t = nbnn_scores(exact, weights.w_full, weights.opr(n_q)), exact.amin(dim=2)
        entries = rows.numel() * db.num_parts if db.valid is None else int(db.valid[rows].sum())
        state = _State(d2, tau, t, rows, query_feats, weights.squared)
        return Found(db.ids[hyp_rows], scores, entries, state)

    @staticmethod
    def _candidates(
        d2: Tensor, tau: Tensor, n_hypotheses: int, weights: NBNNWeights
    ) -> tuple[Tensor, Tensor]:
        """(n_q, R) GEMM nearest-part distances and the positions (ascending) of the rows whose NBNN
        score interval can reach the top-Y."""
        near = d2.amin(dim=2)  # (n_q, R)
        tol = tau[:, None]
        lo, hi = (near - tol).clamp_min(0), near + tol
        if not weights.squared:
            lo, hi = lo.sqrt(), hi.sqrt()
        n_q = d2.shape[0]
        w_opr = weights.opr(n_q)
        s_lo = (weights.w_full * lo[0] + w_opr * lo[1:].sum(dim=0)) * (1 - SLACK * n_q)
        s_hi = (weights.w_full * hi[0] + w_opr * hi[1:].sum(dim=0)) * (1 + SLACK * n_q)
        y = min(n_hypotheses, s_hi.numel())
        if n_hypotheses < 1:
            raise ValueError(f"n_hypotheses must be >= 1, got {n_hypotheses}")
        bound = s_hi.kthvalue(y).values
        approx = near if weights.squared else near.sqrt()
        return approx, torch.nonzero(s_lo <= bound).reshape(-1)

    def ranks(self, found: Found) -> Tensor:
        st: _State = found.state
        db = self._require()
        n_q, n = st.d2.shape[0], st.d2.shape[2]
        t_sq = st.t.double() if st.squared else st.t.double().square()  # (n_q, Y) in d2 units
        tol = st.tau.double()[:, None]
        below = (t_sq * (1 - SLACK) - tol).float()  # d2 < below: surely strictly closer
        above = (t_sq * (1 + SLACK) + tol).float()  # d2 >= above: surely not closer
        flat = st.d2.reshape(n_q, -1)
        part, entry = torch.nonzero(
            flat < above.amax(dim=1, keepdim=True), as_tuple=True
        )  # all that can count
        vals = flat[part, entry]  # (P,)
        sure = vals[:, None] < below[part]  # (P, Y)
        band = (vals[:, None] < above[part]) & ~sure  # the GEMM value cannot decide these
        pick = band.any(dim=1).nonzero().reshape(-1)
        if pick.numel():  # cdist on the undecided (part, entry) pairs only: the dense path's values
            p, e = part[pick], entry[pick]
            f = db.feats[st.rows[e // n], e % n]
            exact = torch.cdist(st.query[p][:, None], f[:, None], compute_mode="donot_use_mm_for_euclid_dist")
            exact = exact.reshape(-1)
            exact = exact.square() if st.squared else exact
            sure[pick] |= band[pick] & (exact[:, None] < st.t[p])
        counts = torch.zeros(st.t.shape, dtype=torch.long, device=flat.device)
        counts.index_add_(0, part, sure.long())
        return (counts + 1).T.contiguous()
