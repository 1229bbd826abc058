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


@dataclass(frozen=True)
class NBNNWeights:
    """How an NBNN image distance is summed (§6.3): the detector's ``w_full``, ``w_opr``, ``squared``."""

    w_full: float = 1.0
    w_opr: float = 1.0 / 20
    squared: bool = False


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
            self._view = FeatureDatabase(self._ids[: self._size], self._feats[: self._size], self._valid)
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
        """Append ``database``'s images (ids new to the map) to the map."""
        if self._size == 0:
            self.database = database
        else:
            if self._valid is not None or database.valid is not None:
                raise ValueError("padded databases (valid masks) cannot be appended to")
            need = self._size + database.num_images
            if need > self._ids.shape[0]:  # grow the buffers geometrically
                cap = max(need, 2 * self._ids.shape[0])
                ids = self._ids.new_empty(cap)
                feats = self._feats.new_empty((cap, *self._feats.shape[1:]))
                ids[: self._size], feats[: self._size] = self._ids[: self._size], self._feats[: self._size]
                self._ids, self._feats = ids, feats
            self._ids[self._size : need] = database.ids.to(self._ids.device)
            self._feats[self._size : need] = database.feats.to(self._feats.device)
            self._size, self._view = need, None  # the next view checks the ids are unique
        self._added(database)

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
