"""``index=faiss_*``: approximate (or, ``flat``, brute-force) kNN over the map's part features with
faiss (docs/architecture.md §6.13). faiss is an optional dependency (``pip install -e ".[faiss]"``).

Per query, each part's ``depth`` nearest entries (one ``search`` call for all parts, restricted to the
query's database with an ``IDSelectorBitmap``):

- LCD: the map images met in any part's list are the candidates; they are rescored with the exact
  NBNN distance (cdist on their stored features) and the ``Y`` best kept. The approximation is only in
  which images become candidates: an image none of whose parts is in any list is missed.
- ICD: part ``j``'s rank of hypothesis ``h`` is ``1 + #(listed entries closer than h's best part)``,
  threshold and listed distances exact (cdist, recomputed for the listed entries). With ``flat`` this
  is the exact rank whenever it is ``<= depth`` and ``depth + 1`` (a lower bound) otherwise, so
  ``|1/r_reported - 1/r| <= 1/(depth + 1)``. IVF and HNSW may miss closer entries, so their ranks can
  only be lower still; IVF-PQ chooses its lists by PQ-approximate distances.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import torch
from torch import Tensor

from lcdicd_zoo.markers import Count, NonNegativeInt, PositiveInt
from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.retrieval.index.base import Found, MapIndex, NBNNWeights, allowed_rows
from lcdicd_zoo.retrieval.nbnn import nbnn_scores, top_hypotheses

Kind = Literal["flat", "ivf", "ivfpq", "hnsw"]
KINDS = typing.get_args(Kind)


def _faiss() -> Any:
    try:
        import faiss
    except ImportError as err:  # pragma: no cover - depends on the install
        raise ImportError('the faiss index backends need faiss-cpu: pip install -e ".[faiss]"') from err
    return faiss


@dataclass
class _State:
    dist: Tensor  # (n_q, depth) exact distances of the listed entries (squared if asked), +inf: none
    t: Tensor  # (n_q, Y) exact best-part distance of each hypothesis


class FaissIndex(MapIndex):
    """``kind``: flat (IndexFlatL2), ivf (IndexIVFFlat), ivfpq (IndexIVFPQ), hnsw (IndexHNSWFlat)."""

    def __init__(
        self,
        kind: Kind = "flat",
        depth: Count = 100,  # entries listed per query part
        nlist: Count = 1024,
        nprobe: Count = 16,
        pq_m: PositiveInt = 32,
        pq_bits: PositiveInt = 8,
        hnsw_m: PositiveInt = 32,
        ef_construction: PositiveInt = 80,
        ef_search: PositiveInt = 128,
        threads: NonNegativeInt = 0,
    ) -> None:
        super().__init__()
        if kind not in KINDS:
            raise ValueError(f"unknown faiss index kind {kind!r}; choose from {KINDS}")
        if depth < 1:
            raise ValueError(f"depth must be >= 1, got {depth}")
        self.kind, self.depth, self.nlist, self.nprobe = kind, int(depth), int(nlist), int(nprobe)
        self.pq_m, self.pq_bits, self.hnsw_m = int(pq_m), int(pq_bits), int(hnsw_m)
        self.ef_construction, self.ef_search, self.threads = (
            int(ef_construction),
            int(ef_search),
            int(threads),
        )
        self.index: Any = None
        self._pending: list[np.ndarray] = []  # IVF: entries added before training (trained at first search)

    def _new_index(self, dim: int) -> Any:
        faiss = _faiss()
        if self.kind == "flat":
            return faiss.IndexFlatL2(dim)
        if self.kind == "hnsw":
            index = faiss.IndexHNSWFlat(dim, self.hnsw_m)
            index.hnsw.efConstruction = self.ef_construction
            return index
        quantizer = faiss.IndexFlatL2(dim)
        if self.kind == "ivf":
            return faiss.IndexIVFFlat(quantizer, dim, self.nlist)
        return faiss.IndexIVFPQ(quantizer, dim, self.nlist, self.pq_m, self.pq_bits)

    def _added(self, database: FeatureDatabase) -> None:
        if self.num_images == database.num_images:  # build(): a fresh index
            self.index, self._pending = self._new_index(database.feats.shape[2]), []
            self._entry_row = torch.empty(0, dtype=torch.long)
            self._entry_slot = torch.empty(0, dtype=torch.long)
        self._set_threads()
        # only real parts go in (a ragged map's padded slots do not); faiss label l is entry
        # (map row _entry_row[l], part slot _entry_slot[l])
        valid = database.mask.cpu()
        rows = torch.arange(self.num_images - database.num_images, self.num_images)[:, None]
        slots = torch.arange(database.num_parts)[None]
        self._entry_row = torch.cat([self._entry_row, rows.expand_as(valid)[valid]])
        self._entry_slot = torch.cat([self._entry_slot, slots.expand_as(valid)[valid]])
        entries = database.feats.detach().cpu()[valid].numpy()
        entries = np.ascontiguousarray(entries, dtype=np.float32)
        if self.index.is_trained:
            self.index.add(entries)
        else:
            self._pending.append(entries)

    def _set_threads(self) -> None:
        _faiss().omp_set_num_threads(self.threads or torch.get_num_threads())

    def ensure_trained(self) -> None:
        """IVF: train the coarse quantizer (and PQ) on every entry added so far, then add them (once)."""
        if self.index.is_trained:
            return
        data = np.concatenate(self._pending)
        if data.shape[0] < self.nlist:
            raise ValueError(
                f"faiss {self.kind}: {data.shape[0]} entries cannot train nlist={self.nlist} lists"
            )
        self.index.train(data)
        self.index.add(data)
        self._pending = []

    def _params(self, allowed: Tensor | None) -> Any:
        faiss = _faiss()
        kwargs: dict[str, Any] = {}
        if allowed is not None:
            bits = np.packbits(allowed.cpu().numpy(), bitorder="little")
            kwargs["sel"] = faiss.IDSelectorBitmap(allowed.numel(), faiss.swig_ptr(bits))
            self._keep = bits  # the selector reads this buffer during the search
        if self.kind in ("ivf", "ivfpq"):
            return faiss.SearchParametersIVF(nprobe=self.nprobe, **kwargs)
        if self.kind == "hnsw":
            return faiss.SearchParametersHNSW(efSearch=max(self.ef_search, self.depth), **kwargs)
        return faiss.SearchParameters(**kwargs) if kwargs else None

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
        if n_hypotheses < 1:
            raise ValueError(f"n_hypotheses must be >= 1, got {n_hypotheses}")
        self._set_threads()
        self.ensure_trained()
        rows_ok = None if allowed_ids is None else allowed_rows(db, allowed_ids.to(db.ids.device)).cpu()
        entries_ok = None if rows_ok is None else rows_ok[self._entry_row]
        q = np.ascontiguousarray(query_feats.detach().cpu().numpy(), dtype=np.float32)
        dist, labels = self.index.search(q, self.depth, params=self._params(entries_ok))
        labels_t = torch.from_numpy(labels)
        dev = db.feats.device
        dist_t = self._listed(query_feats, db, self._entries(labels_t), labels_t, weights.squared)
        w_opr = weights.opr(query_feats.shape[0])
        if hypothesis_ids is None:
            cand = torch.unique(self._entry_row[labels_t[labels_t >= 0]]).to(dev)  # ascending map rows
            exact = self._exact(query_feats, db, cand, weights.squared)
            order, scores = top_hypotheses(nbnn_scores(exact, weights.w_full, w_opr), n_hypotheses)
            hyp_rows, t = cand[order], exact[:, order].amin(dim=2)
        else:
            hyp_rows = db.rows_of(hypothesis_ids)
            exact = self._exact(query_feats, db, hyp_rows, weights.squared)
            scores, t = nbnn_scores(exact, weights.w_full, w_opr), exact.amin(dim=2)
        searched = self._entry_row.numel() if entries_ok is None else int(entries_ok.sum())
        return Found(db.ids[hyp_rows], scores, searched, _State(dist_t, t.cpu()))

    def _entries(self, labels: Tensor) -> tuple[Tensor, Tensor]:
        """(map rows, part slots) of faiss labels (-1, "none", read as label 0)."""
        ok = labels.clamp_min(0)
        return self._entry_row[ok], self._entry_slot[ok]

    @staticmethod
    def _listed(
        query: Tensor, db: FeatureDatabase, entries: tuple[Tensor, Tensor], labels: Tensor, squared: bool
    ) -> Tensor:
        """(n_q, depth) exact (cdist) distances of each part's listed entries, +inf where none."""
        dev = db.feats.device
        listed = db.feats[entries[0].to(dev), entries[1].to(dev)]  # (n_q, depth, D)
        # one batched cdist: batch j is query part j against its own list (no loop over parts)
        d = torch.cdist(query[:, None, :], listed, compute_mode="donot_use_mm_for_euclid_dist")[:, 0]
        d = d.square() if squared else d
        return d.masked_fill(labels.to(dev) < 0, float("inf")).cpu()

    @staticmethod
    def _exact(query: Tensor, db: FeatureDatabase, rows: Tensor, squared: bool) -> Tensor:
        d = torch.cdist(
            query, db.feats[rows].reshape(-1, db.feats.shape[2]), compute_mode="donot_use_mm_for_euclid_dist"
        )
        d = d.square() if squared else d
        d = d.reshape(query.shape[0], rows.numel(), -1)
        if db.valid is not None:  # padded slots never match
            d = d.masked_fill(~db.valid[rows][None], float("inf"))
        return d

    def ranks(self, found: Found) -> Tensor:
        st: _State = found.state
        closer = (st.dist[:, None, :] < st.t[:, :, None]).sum(dim=2)  # (n_q, Y), at most depth
        return (closer + 1).T.contiguous().to(found.hypothesis_ids.device)
