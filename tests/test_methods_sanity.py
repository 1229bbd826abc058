"""The registry and the random / oracle detectors."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from lcdicd_zoo.data.format_v1 import load_benchmark
from lcdicd_zoo.methods import METHODS, OracleDetector, PrepareContext, Query, RandomDetector, list_methods
from lcdicd_zoo.registry import Registry


def test_registry_lists_with_patterns_and_refuses_duplicates() -> None:
    assert {"random", "oracle"} <= set(list_methods())
    assert list_methods("ora*") == ["oracle"]
    r: Registry[type] = Registry("thing")
    r.register("a")(int)
    r.register("a")(int)  # the same object again is harmless (module reloads)
    with pytest.raises(ValueError, match="thing 'a' is already registered"):
        r.register("a")(float)
    with pytest.raises(KeyError, match="unknown thing 'b'; registered: a"):
        r.get("b")
    assert METHODS.get("random") is RandomDetector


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
    d.prepare(b, PrepareContext())
    loc = d.predict(_query(b, 20)).loc
    assert loc.shape == (30, 40) and int(loc.sum()) == 230
    assert loc[3, 2] == 1 and loc[2, 2] == 0 and loc[10, 11] == 1 and loc[11, 11] == 0
