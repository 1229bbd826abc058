"""The random and oracle detectors."""

from __future__ import annotations

from pathlib import Path

import torch

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import load_benchmark
from lcdicd_zoo.detector import Query
from lcdicd_zoo.models.sanity.detector import OracleDetector, RandomDetector


def _query(bench, qid: int) -> Query:
    rec = bench.image(qid)
    return Query(rec, torch.zeros(3, rec.height, rec.width), torch.tensor([10, 11, 12]), None)


def test_random_is_seeded_per_query_and_order_free(small_benchmark: Path) -> None:
    b = load_benchmark(small_benchmark)
    d = RandomDetector(seed=1)
    a1, a2 = d.predict(_query(b, 20)).loc, d.predict(_query(b, 21)).loc
    assert a1.shape == (30, 40)
    assert torch.equal(RandomDetector(seed=1).predict(_query(b, 20)).loc, a1)  # order does not matter
    assert not torch.equal(a1, a2) and not torch.equal(RandomDetector(seed=2).predict(_query(b, 20)).loc, a1)


def test_oracle_marks_exactly_the_boxes(small_benchmark: Path) -> None:
    """Query 20 (40x30): box [2,3,12,11) -> 10x8 = 80 px; box [20,5.5,35.5,15.5) -> u 20..34 (15),
    v 5..14 (centres 5.5..14.5 in [5.5, 15.5): 10 rows) = 150 px; disjoint -> 230 px."""
    b = load_benchmark(small_benchmark)
    d = OracleDetector()
    d.prepare(b, RunContext())
    loc = d.predict(_query(b, 20)).loc
    assert loc.shape == (30, 40) and int(loc.sum()) == 230
    assert loc[3, 2] == 1 and loc[2, 2] == 0 and loc[10, 11] == 1 and loc[11, 11] == 0
