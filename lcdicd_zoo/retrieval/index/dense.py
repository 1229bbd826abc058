"""``index=dense``: today's path, one ``(n_q, M, n)`` distance matrix per query over the query's
database (``torch.cdist`` or ``mm``), NBNN and ranks on it (docs/architecture.md §6.3, §6.4)."""

from __future__ import annotations

from torch import Tensor

from lcdicd_zoo.retrieval.database import icd_ranks, lcd_search
from lcdicd_zoo.retrieval.index.base import Found, MapIndex, NBNNWeights
from lcdicd_zoo.retrieval.nbnn import Distance
from lcdicd_zoo.retrieval.ranks import RankMethod


class DenseIndex(MapIndex):
    """The reference backend: the exact numbers every other backend is measured against."""

    def __init__(self, distance: Distance = "exact", rank_method: RankMethod = "count") -> None:
        super().__init__()
        self.distance, self.rank_method = distance, rank_method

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
        if allowed_ids is not None:
            db = db.subset(allowed_ids.to(db.ids.device))
        found = lcd_search(
            query_feats,
            db,
            n_hypotheses,
            hypothesis_ids=hypothesis_ids,
            w_full=weights.w_full,
            w_opr=weights.w_opr,
            squared=weights.squared,
            distance=self.distance,
            opr_weighting=weights.opr_weighting,
        )
        return Found(found.hypothesis_ids, found.hypothesis_scores, db.num_entries, found)

    def ranks(self, found: Found) -> Tensor:
        return icd_ranks(found.state, self.rank_method)
