"""``eval.protocol=sequential``: queries in time order against a map that grows (docs/architecture.md §7).

Sessions are ordered by their first image id (the capture order of a format-v1 folder or of the
synthetic generator), frames within a session by id. Query ``q`` of session ``s`` sees the map images
of the sessions before ``s`` (all of them, as a SLAM map would hold them), less the same-place images
other than its GT reference and its own file (the offline protocol's rule, so LCD recall counts the
same thing). A query whose GT reference is not in an earlier session has no loop to close and is left
out (the run logs how many). Before each query the detector's map grows to the earlier sessions'
images (:meth:`~lcdicd_zoo.detector.ChangeDetector.grow_map`).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.evaluation.inputs import ProtocolInputError
from lcdicd_zoo.evaluation.protocol.sampling import CandidateSampler, QueryPlan


def session_order(bench: Benchmark) -> dict[str, int]:
    """Session name -> its position in time: sessions sorted by their smallest image id."""
    first: dict[str, int] = {}
    for im in bench.images:
        first[im.session] = min(first.get(im.session, im.id), im.id)
    return {s: i for i, s in enumerate(sorted(first, key=first.__getitem__))}


def sequential_plan(bench: Benchmark, queries: Sequence[int]) -> QueryPlan:
    """Queries in time order, each one's candidates and the map it is asked against (``map_ids``, every
    map image id of the earlier sessions); ``skipped``: the queries whose GT reference is in the same
    or a later session."""
    order = session_order(bench)
    sampler = CandidateSampler(bench, n="all")
    maps = sorted(bench.by_role("map"), key=lambda im: im.id)
    timed = sorted(queries, key=lambda q: (order[bench.image(q).session], q))
    kept, skipped, candidates, map_ids = [], [], {}, {}
    for q in timed:
        t = order[bench.image(q).session]
        ref = bench.image(bench.reference_of(q))
        if order[ref.session] >= t:
            skipped.append(q)
            continue
        earlier = [im.id for im in maps if order[im.session] < t]
        allowed = set(earlier) & {int(i) for i in sampler.eligible(q)}
        kept.append(q)
        candidates[q] = torch.tensor(sorted(allowed | {ref.id}), dtype=torch.long)
        map_ids[q] = earlier
    if not kept:
        raise ProtocolInputError(
            f"{bench.root}: eval.protocol=sequential: no query has its GT reference in an earlier session"
        )
    return QueryPlan(kept, candidates, map_ids, skipped)
