"""The map's feature database and the per-query LCD-ICD search: NBNN hypotheses and their part ranks
from one distance matrix (docs/architecture.md §6.3, §6.4)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import torch
from torch import Tensor

from lcdicd_zoo.retrieval.nbnn import nbnn_scores, opr_weight, part_distances, top_hypotheses
from lcdicd_zoo.retrieval.ranks import part_ranks


@dataclass(frozen=True, eq=False)  # tensor fields: identity equality and hash
class FeatureDatabase:
    """``M`` map images with up to ``n`` part features each (ragged: padded, with a mask).

    ``ids`` (M,) long map image ids; ``feats`` (M, n, D), ``n`` the largest part count. Image ``m``'s
    real parts are the slots where ``valid`` (M, n) bool is true, always its first ``counts[m]``
    (None = every slot real, e.g. grid5). Padded slots hold zeros, never match and never rank
    (docs/architecture.md §6.3). :meth:`from_parts` builds one from per-image ``(n_m, D)`` features.
    """

    ids: Tensor
    feats: Tensor
    valid: Tensor | None = None

    def __post_init__(self) -> None:
        if self.feats.ndim != 3:
            raise ValueError(f"feats must be (M, n, D), got shape {tuple(self.feats.shape)}")
        if self.ids.shape != (self.feats.shape[0],):
            raise ValueError(f"ids must be ({self.feats.shape[0]},), got shape {tuple(self.ids.shape)}")
        if self.valid is not None and self.valid.shape != self.feats.shape[:2]:
            raise ValueError(f"valid must be {tuple(self.feats.shape[:2])}, got {tuple(self.valid.shape)}")
        if torch.unique(self.ids).numel() != self.ids.numel():
            raise ValueError("ids must be unique")

    @classmethod
    def from_parts(cls, ids: Tensor | list[int], parts: list[Tensor]) -> FeatureDatabase:
        """A database of per-image ``(n_m, D)`` features, padded to the largest ``n_m`` (zeros) with a
        ``valid`` mask; ``valid`` is None when every image has the same count (no padding)."""
        ids = torch.as_tensor(ids, dtype=torch.long).reshape(-1)
        if len(parts) != ids.numel() or not parts:
            raise ValueError(f"need one (n_m, D) tensor per id, got {len(parts)} for {ids.numel()} ids")
        counts = torch.tensor([p.shape[0] for p in parts])
        if (counts < 1).any():
            raise ValueError("every image needs at least one part (box 0, the full image)")
        if bool((counts == counts[0]).all()):
            return cls(ids, torch.stack(parts))
        feats = torch.nn.utils.rnn.pad_sequence(list(parts), batch_first=True)  # zeros past n_m
        valid = torch.arange(feats.shape[1])[None, :] < counts[:, None]
        return cls(ids, feats, valid)

    @property
    def counts(self) -> Tensor:
        """(M,) long number of real parts of each image."""
        if self.valid is None:
            return torch.full((self.num_images,), self.num_parts, dtype=torch.long, device=self.ids.device)
        return self.valid.sum(dim=1)

    @property
    def mask(self) -> Tensor:
        """(M, n) bool: which slots are real parts (``valid``, or all true when there is none)."""
        if self.valid is None:
            return torch.ones(self.feats.shape[:2], dtype=torch.bool, device=self.feats.device)
        return self.valid

    def parts(self, row: int) -> Tensor:
        """(n_m, D) real part features of database row ``row``."""
        return self.feats[row] if self.valid is None else self.feats[row][self.valid[row]]

    @cached_property
    def sq_norms(self) -> Tensor:
        """(M, n) squared norms of the features, computed once for the ``mm`` distance method."""
        return self.feats.square().sum(dim=2)

    @property
    def num_images(self) -> int:
        return self.feats.shape[0]

    @property
    def num_parts(self) -> int:
        """The part slots per image: the largest part count."""
        return self.feats.shape[1]

    @property
    def num_entries(self) -> int:
        """Length of every rank list: the real part features in the database (the worst rank)."""
        return int(self.valid.sum()) if self.valid is not None else self.feats.shape[0] * self.feats.shape[1]

    def rows_of(self, ids: Tensor | list[int]) -> Tensor:
        """(k,) long row indices of map image ``ids``; an unknown id is an error naming it."""
        ids = torch.as_tensor(ids, dtype=torch.long, device=self.ids.device).reshape(-1)
        match = ids[:, None] == self.ids[None, :]  # (k, M)
        missing = ~match.any(dim=1)
        if missing.any():
            raise KeyError(f"map image ids not in the database: {ids[missing].tolist()}")
        return match.to(torch.int8).argmax(dim=1)

    def subset(self, ids: Tensor | list[int]) -> FeatureDatabase:
        """The database restricted to ``ids``, rows in the order given (e.g. a query's N-image database)."""
        rows = self.rows_of(ids)
        valid = self.valid[rows] if self.valid is not None else None
        return FeatureDatabase(ids=self.ids[rows], feats=self.feats[rows], valid=valid)


def _distances(query_feats: Tensor, database: FeatureDatabase, squared: bool, method: str) -> Tensor:
    norms = database.sq_norms if method == "mm" else None
    return part_distances(query_feats, database.feats, database.valid, squared, method, norms)


class LCDSearch(NamedTuple):
    """The LCD step's result, kept for the ICD step: the one distance matrix and the hypotheses."""

    dist: Tensor  # (n_q, M, n) part distances to every database entry
    rows: Tensor  # (Y,) database rows of the hypotheses, best first
    hypothesis_ids: Tensor  # (Y,) long map image ids
    hypothesis_scores: Tensor  # (Y,) float NBNN distances, lower = more similar


class LCDICDResult(NamedTuple):
    """Hypotheses best first and the part ranks of each (a plain tuple for unpacking)."""

    hypothesis_ids: Tensor  # (Y,) long map image ids
    hypothesis_scores: Tensor  # (Y,) float NBNN distances, lower = more similar
    ranks: Tensor  # (Y, n_q) int64, r[h, j] = min_k r_hjk, 1-based, in [1, database.num_entries]


def lcd_search(
    query_feats: Tensor,
    database: FeatureDatabase,
    n_hypotheses: int = 10,
    *,
    hypothesis_ids: Tensor | list[int] | None = None,
    w_full: float = 1.0,
    w_opr: float = 1.0 / 20,
    squared: bool = False,
    distance: str = "exact",
    opr_weighting: str = "per_part",
) -> LCDSearch:
    """LCD: the one distance matrix, then the ``n_hypotheses`` NBNN-best map images, best first.

    ``hypothesis_ids`` given (e.g. the GT reference alone, the GT-viewpoint setting): those images
    in the order given, with their NBNN scores, instead of a search. Ties in the NBNN score keep
    database order (``distance``: see :data:`~lcdicd_zoo.retrieval.nbnn.DISTANCE_METHODS`; each
    non-full query part weighs :func:`~lcdicd_zoo.retrieval.nbnn.opr_weight` of ``w_opr``).
    """
    w_opr = opr_weight(w_opr, query_feats.shape[0], opr_weighting)
    if hypothesis_ids is None:
        dist = _distances(query_feats, database, squared, distance)
        rows, scores = top_hypotheses(nbnn_scores(dist, w_full, w_opr), n_hypotheses)
    else:
        rows = database.rows_of(hypothesis_ids)
        dist = _distances(query_feats, database, squared, distance)
        scores = nbnn_scores(dist[:, rows], w_full, w_opr)
    return LCDSearch(dist, rows, database.ids[rows], scores)


def icd_ranks(search: LCDSearch, rank_method: str = "count") -> Tensor:
    """ICD on top of LCD: ``(Y, n_q)`` part ranks of the hypotheses, counted on LCD's distances."""
    return part_ranks(search.dist, search.rows, method=rank_method)


def lcd_icd_scores(
    query_feats: Tensor,
    database: FeatureDatabase,
    n_hypotheses: int = 10,
    w_full: float = 1.0,
    w_opr: float = 1.0 / 20,
    squared: bool = False,
    rank_method: str = "count",
    distance: str = "exact",
    opr_weighting: str = "per_part",
) -> LCDICDResult:
    """Simultaneous LCD-ICD search: the ``n_hypotheses`` NBNN-best map images and their part ranks.

    ``query_feats`` (n_q, D), row 0 the full image; one distance matrix serves both steps.
    """
    found = lcd_search(
        query_feats,
        database,
        n_hypotheses,
        w_full=w_full,
        w_opr=w_opr,
        squared=squared,
        distance=distance,
        opr_weighting=opr_weighting,
    )
    return LCDICDResult(found.hypothesis_ids, found.hypothesis_scores, icd_ranks(found, rank_method))


def lcd_icd_scores_for(
    query_feats: Tensor,
    database: FeatureDatabase,
    hypothesis_ids: Tensor | list[int],
    w_full: float = 1.0,
    w_opr: float = 1.0 / 20,
    squared: bool = False,
    rank_method: str = "count",
    distance: str = "exact",
    opr_weighting: str = "per_part",
) -> LCDICDResult:
    """Given hypotheses (e.g. the GT reference alone, the GT-viewpoint setting): their NBNN scores and
    part ranks, in the order given, against the whole database (one distance matrix)."""
    found = lcd_search(
        query_feats,
        database,
        hypothesis_ids=hypothesis_ids,
        w_full=w_full,
        w_opr=w_opr,
        squared=squared,
        distance=distance,
        opr_weighting=opr_weighting,
    )
    return LCDICDResult(found.hypothesis_ids, found.hypothesis_scores, icd_ranks(found, rank_method))
