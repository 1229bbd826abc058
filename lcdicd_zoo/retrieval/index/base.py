"""The index interface: a growing map of part features, searched per query in two steps, LCD (the
top-Y NBNN hypotheses) then ICD (their part ranks), as :func:`lcdicd_zoo.retrieval.lcd_search` and
:func:`lcdicd_zoo.retrieval.icd_ranks` do (docs/architecture.md §6.3, §6.4, §6.13)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import torch
from torch import Tensor

from lcdicd_zoo.retrieval.database import FeatureDatabase
from lcdicd_zoo.retrieval.nbnn import opr_weight


@dataclass(frozen=True)
class NBNNWeights:
    """How an NBNN image distance is summed (§6.3): the detector's ``w_full``, ``w_opr``, ``squared``
    and ``opr_weighting`` (how ``w_opr`` generalises to another part count)."""

    w_full: float = 1.0
    w_opr: float = 1.0 / 20
    squared: bool = False
    opr_weighting: str = "per_part"

    def opr(self, n_query_parts: int) -> float:
        """The weight of each non-full part of a query of ``n_query_parts`` parts."""
        return opr_weight(self.w_opr, n_query_parts, self.opr_weighting)


@dataclass
class Found:
    """LCD's answer, kept for the ICD step: hypotheses best first and the backend's own state."""

    hypothesis_ids: Tensor  # (Y,) long map image ids
    hypothesis_scores: Tensor  # (Y,) float NBNN distances, lower = more similar
    num_entries: int  # length of every rank list (the worst rank): real entries searched
    state: Any = None  # whatever the backend's ranks() needs (distances, kNN lists)


class MapIndex(ABC):
    """A map of images x parts; ``build`` or ``add`` fill it, ``lcd`` then ``ranks`` search it.

    ``allowed_ids`` restricts one query's search to those map images (the protocol's per-query
    database); ``hypothesis_ids`` skips the search and scores those images (the GT-viewpoint setting).
    """

    def __init__(self) -> None:
        self._ids: Tensor | None = None  # (capacity,) buffers, doubled when full: add() is amortised O(1)
        self._feats: Tensor | None = None  # (capacity, n, D)
        self._size = 0
        self._valid: Tensor | None = None
        self._view: FeatureDatabase | None = None

    @property
    def database(self) -> FeatureDatabase | None:
        """The map as a :class:`FeatureDatabase` (views of the buffers), or None when empty."""
        if self._view is None and self._size:
            valid = None if self._valid is None else self._valid[: self._size]
            self._view = FeatureDatabase(self._ids[: self._size], self._feats[: self._size], valid)
        return self._view

    @database.setter
    def database(self, database: FeatureDatabase | None) -> None:
        self._ids = self._feats = self._valid = self._view = None
        self._size = 0
        if database is not None:
            self._ids, self._feats, self._valid = database.ids, database.feats, database.valid
            self._size, self._view = database.num_images, database

    def build(self, database: FeatureDatabase) -> None:
        """Replace the map by ``database``."""
        self.database = None
        self.add(database)

    def add(self, database: FeatureDatabase) -> None:
        """Append ``database``'s images (ids new to the map) to the map.

        Part counts may differ: the map keeps ``n`` = the largest count so far and a ``valid`` mask
        (padded slots zero); a wider image widens the buffers once (a copy), narrower ones are padded.
        """
        if self._size == 0:
            self.database = database
        else:
            n_old, n_new = self._feats.shape[1], database.num_parts
            if n_new > n_old:  # widen the part slots: pad the map's images
                self._feats = torch.nn.functional.pad(self._feats, (0, 0, 0, n_new - n_old))
                self._valid = self._valid_or_all(n_old, self._feats.shape[0])
                self._valid = torch.nn.functional.pad(self._valid, (0, n_new - n_old), value=False)
            n = self._feats.shape[1]
            feats, valid = database.feats, database.valid
            if n_new < n or (valid is not None and self._valid is None):
                self._valid = self._valid_or_all(n, self._feats.shape[0])
                feats = torch.nn.functional.pad(feats, (0, 0, 0, n - n_new))
                valid = torch.nn.functional.pad(database.mask, (0, n - n_new), value=False)
            need = self._size + database.num_images
            if need > self._ids.shape[0]:  # grow the buffers geometrically
                cap = max(need, 2 * self._ids.shape[0])
                ids = self._ids.new_empty(cap)
                grown = self._feats.new_zeros((cap, *self._feats.shape[1:]))
                ids[: self._size], grown[: self._size] = self._ids[: self._size], self._feats[: self._size]
                self._ids, self._feats = ids, grown
                if self._valid is not None:
                    mask = self._valid.new_zeros((cap, n))
                    mask[: self._size] = self._valid[: self._size]
                    self._valid = mask
            self._ids[self._size : need] = database.ids.to(self._ids.device)
            self._feats[self._size : need] = feats.to(self._feats.device)
            if self._valid is not None:
                new_valid = database.mask if valid is None else valid  # None: no padding, n_new == n
                self._valid[self._size : need] = new_valid.to(self._valid.device)
            self._size, self._view = need, None  # the next view checks the ids are unique
        self._added(database)

    def _valid_or_all(self, n: int, rows: int) -> Tensor:
        """The (capacity, n) valid mask, all true where the map had none."""
        if self._valid is not None:
            return self._valid
        return torch.ones(rows, n, dtype=torch.bool, device=self._feats.device)

    def _added(self, database: FeatureDatabase) -> None:  # noqa: B027 - optional hook
        """Backend hook after ``add`` (e.g. insert into a faiss index)."""

    @property
    def num_images(self) -> int:
        return 0 if self.database is None else self.database.num_images

    def _require(self) -> FeatureDatabase:
        if self.database is None or self.database.num_images == 0:
            raise RuntimeError("the map index is empty: build() or add() first")
        return self.database

    @abstractmethod
    def lcd(
        self,
        query_feats: Tensor,
        n_hypotheses: int,
        weights: NBNNWeights,
        *,
        allowed_ids: Tensor | None = None,
        hypothesis_ids: Tensor | list[int] | None = None,
    ) -> Found:
        """LCD: the ``n_hypotheses`` NBNN-best map images of ``query_feats`` (n_q, D), row 0 = full image."""

    @abstractmethod
    def ranks(self, found: Found) -> Tensor:
        """ICD: ``(Y, n_q)`` int64 part ranks of the hypotheses, ``1 + #(entries strictly closer)``."""


def allowed_rows(database: FeatureDatabase, allowed_ids: Tensor | None) -> Tensor | None:
    """(M,) bool rows a query may search (None = all)."""
    if allowed_ids is None:
        return None
    mask = torch.zeros(database.num_images, dtype=torch.bool, device=database.ids.device)
    mask[database.rows_of(allowed_ids)] = True
    return mask
