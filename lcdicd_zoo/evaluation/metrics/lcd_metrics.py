"""Loop-closure detection metrics: recall@K of the GT reference and its mean rank.

Definitions:

- rank of the GT = its 1-based position in the query's ranked hypotheses (best first). When the
  GT is not among the returned hypotheses (e.g. only the top Y were returned), its rank is None:
  it counts as a miss at every K and is left out of the mean rank; ``n_missing`` says how often.
  Return full rankings to make the mean rank cover every query.
- recall@K [%] = 100 * (queries whose GT rank <= K) / (evaluated queries).
- mean_rank = mean of the GT ranks that exist (None if the GT was never returned).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from torch import Tensor

from lcdicd_zoo.evaluation.inputs import ProtocolInputError

RECALL_KS = (1, 5, 10)


@dataclass(frozen=True)
class LCDResult:
    """recall@K [%] per K, mean GT rank (over queries where it was returned), per-query ranks."""

    recall_at: dict[int, float]
    mean_rank: float | None
    ranks: dict[int, int | None]
    n_queries: int
    n_missing: int

    def summary(self) -> dict[str, object]:
        return {
            "recall_at": {str(k): v for k, v in self.recall_at.items()},
            "mean_rank": self.mean_rank,
            "n_queries": self.n_queries,
            "n_missing": self.n_missing,
        }


def gt_rank(query_id: int, hypotheses: Sequence[int] | Tensor, reference_id: int) -> int | None:
    """1-based position of ``reference_id`` in ``hypotheses``, None when absent; duplicates are refused."""
    hyps = hypotheses.tolist() if isinstance(hypotheses, Tensor) else [int(h) for h in hypotheses]
    if len(set(hyps)) != len(hyps):
        raise ProtocolInputError(f"query {query_id}: ranked hypotheses contain duplicate map ids")
    try:
        return hyps.index(int(reference_id)) + 1
    except ValueError:
        return None


def lcd_metrics(
    hypotheses: Mapping[int, Sequence[int] | Tensor],
    references: Mapping[int, int],
    *,
    ks: Sequence[int] = RECALL_KS,
) -> LCDResult:
    """recall@K and mean GT rank of each query's ranked hypotheses (query id -> map ids, best first).

    ``references`` maps every evaluated query id to its GT reference id (extra entries are ignored).
    """
    if not hypotheses:
        raise ProtocolInputError("no queries to evaluate: no ranked hypotheses given")
    ks = tuple(int(k) for k in ks)
    if not ks or any(k < 1 for k in ks) or len(set(ks)) != len(ks):
        raise ProtocolInputError(f"recall@K needs distinct positive K values, got {ks}")
    ranks: dict[int, int | None] = {}
    for qid in sorted(hypotheses):
        if qid not in references:
            raise ProtocolInputError(f"query {qid}: no GT reference given")
        ranks[qid] = gt_rank(qid, hypotheses[qid], references[qid])
    found = [r for r in ranks.values() if r is not None]
    n = len(ranks)
    recall = {k: 100.0 * sum(r <= k for r in found) / n for k in ks}
    mean_rank = sum(found) / len(found) if found else None
    return LCDResult(recall, mean_rank, ranks, n, n - len(found))
