"""Per-query candidate sets of the paper's protocol: the GT reference plus N - 1 sampled distractors.

A query's candidates are the map images it may retrieve from (``Query.database_ids``; N is
``eval.db_size``). Not to be confused with :mod:`lcdicd_zoo.retrieval.database`, the map's feature
database. Sampling rule for query q with GT reference g (both records of the benchmark):

- Eligible distractors: ``map`` images other than g that share a file name with neither q nor g
  (the protocol never puts a query's own file among its candidates) and whose ``place`` is not the
  place of q or of g, where those places are known. A map image whose place is None is eligible (an
  unknown place, like the paper's random distractor images). With q's and g's places None, only the
  id and file-name rules apply.
- N - 1 of them are drawn without replacement by ``numpy.random.default_rng`` seeded from
  (seed, query id) (SHA-256 of both), over the eligible ids in ascending order: the draw depends
  only on the benchmark, the seed and the query id, not on which other queries are sampled or in
  which order. ``n="all"`` takes every eligible image.
- Fewer eligible images than N - 1: ValueError saying how many there are (never clamped).
- The result is sorted by id (so the GT's position carries no information beyond its id).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np

from lcdicd_zoo.evaluation.inputs import ProtocolInputError

if TYPE_CHECKING:
    import torch

    from lcdicd_zoo.data.format_v1 import Benchmark

DB_SIZE = 100


@dataclass
class QueryPlan:
    """The queries in the order they are asked, each one's candidates (``Query.database_ids``) and, in
    the sequential protocol, the map before each (``engine.plan_queries``)."""

    queries: list[int]
    candidates: dict[int, torch.Tensor]  # query id -> the map ids it may retrieve from (sorted)
    map_ids: dict[int, list[int]] | None = None  # sequential: every map image id of the earlier sessions
    skipped: list[int] = field(default_factory=list)  # sequential: GT reference not in an earlier session


def _rng(seed: int, query_id: int) -> np.random.Generator:
    # The "lcdicd-db" salt predates the module's name; changing it would change every sample.
    digest = hashlib.sha256(f"lcdicd-db/{int(seed)}/{int(query_id)}".encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


class CandidateSampler:
    """Samples per-query candidate sets from one benchmark (map records indexed once, numpy per query)."""

    def __init__(self, bench: Benchmark, *, n: int | Literal["all"] = DB_SIZE, seed: int = 0) -> None:
        if n != "all" and (isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1):
            raise ProtocolInputError(f"database size must be a positive integer or 'all', got {n!r}")
        self.bench, self.n, self.seed = bench, n, int(seed)
        maps = sorted(bench.by_role("map"), key=lambda im: im.id)
        self._ids = np.array([im.id for im in maps], dtype=np.int64)
        self._files = np.array([im.file_name for im in maps], dtype=object)
        self._has_place = np.array([im.place is not None for im in maps], dtype=bool)
        self._place = np.array([im.place if im.place is not None else 0 for im in maps], dtype=np.int64)

    def eligible(self, query_id: int) -> np.ndarray:
        """Ids (ascending) of the map images that may serve as distractors for ``query_id``."""
        query, ref = self._records(query_id)
        ok = (self._ids != ref.id) & (self._files != query.file_name) & (self._files != ref.file_name)
        places = [p for p in (query.place, ref.place) if p is not None]
        if places:
            ok &= ~(self._has_place & np.isin(self._place, places))
        return self._ids[ok]

    def __call__(self, query_id: int) -> list[int]:
        """The candidates of ``query_id``: its GT reference id plus the sampled distractors, sorted."""
        _, ref = self._records(query_id)
        pool = self.eligible(query_id)
        if self.n == "all":
            chosen = pool
        else:
            need = int(self.n) - 1
            if pool.size < need:
                raise ProtocolInputError(
                    f"query {query_id}: a database of N={self.n} needs {need} non-GT map images, but "
                    f"only {pool.size} of the {self._ids.size} map images are eligible (excluded: the GT "
                    f"reference {ref.id}, the query's own file, same-place images); lower N or use "
                    "db_size='all'"
                )
            chosen = pool[_rng(self.seed, query_id).choice(pool.size, size=need, replace=False)]
        return sorted([int(ref.id), *(int(i) for i in chosen)])

    def _records(self, query_id: int):  # -> tuple[ImageRecord, ImageRecord]
        try:
            query = self.bench.image(query_id)
        except KeyError:
            raise ProtocolInputError(f"query {query_id}: no such image in the benchmark") from None
        if query.role != "query":
            raise ProtocolInputError(f"query {query_id}: image has role '{query.role}', expected 'query'")
        try:
            ref = self.bench.image(self.bench.reference_of(query_id))
        except KeyError:
            raise ProtocolInputError(f"query {query_id}: no GT reference (pair) in the benchmark") from None
        if ref.role != "map":
            raise ProtocolInputError(
                f"query {query_id}: GT reference {ref.id} has role '{ref.role}', expected 'map'"
            )
        return query, ref


def sample_candidates(
    bench: Benchmark, query_id: int, *, n: int | Literal["all"] = DB_SIZE, seed: int = 0
) -> list[int]:
    """Map image ids (sorted) of one query's candidates: its GT reference plus N - 1 distractors."""
    return CandidateSampler(bench, n=n, seed=seed)(query_id)


def sample_candidate_sets(
    bench: Benchmark,
    query_ids: Iterable[int] | None = None,
    *,
    n: int | Literal["all"] = DB_SIZE,
    seed: int = 0,
) -> dict[int, list[int]]:
    """The candidates of every query (all ``query`` images by default); each as :func:`sample_candidates`."""
    sampler = CandidateSampler(bench, n=n, seed=seed)
    qids = [im.id for im in bench.by_role("query")] if query_ids is None else list(query_ids)
    if not qids:
        raise ProtocolInputError("no queries to evaluate: the query set is empty")
    return {qid: sampler(qid) for qid in qids}
