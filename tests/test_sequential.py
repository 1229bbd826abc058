"""The sequential protocol (eval.protocol=sequential): time order, a map of earlier sessions only,
growing with add; latency percentiles; and index=exact gives the same tables as index=dense."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import compose

from lcdicd_zoo.commands.eval import run as run_eval
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.evaluation.protocol.engine import latency_percentiles
from lcdicd_zoo.evaluation.protocol.sequential import sequential_plan, session_order


def test_plan_orders_by_session_then_id_and_sees_only_earlier_sessions(tiny_benchmark) -> None:
    bench = tiny_benchmark
    order = session_order(bench)
    firsts = {s: min(im.id for im in bench.images if im.session == s) for s in order}
    assert list(order) == sorted(firsts, key=firsts.__getitem__)
    queries = sorted(im.id for im in bench.by_role("query"))
    plan = sequential_plan(bench, queries)
    assert sorted(plan.queries + plan.skipped) == queries
    keys = [(order[bench.image(q).session], q) for q in plan.queries]
    assert keys == sorted(keys)
    for q in plan.queries:
        t = order[bench.image(q).session]
        ref = bench.reference_of(q)
        assert ref in plan.candidates[q].tolist() and set(plan.candidates[q].tolist()) <= set(plan.map_ids[q])
        assert all(order[bench.image(m).session] < t for m in plan.map_ids[q])
        same_place = {m for m in plan.candidates[q].tolist() if bench.image(m).place == bench.image(q).place}
        assert same_place == {ref}
    for q in plan.skipped:
        assert order[bench.image(bench.reference_of(q)).session] >= order[bench.image(q).session]
    grown = [set(plan.map_ids[q]) for q in plan.queries]
    assert all(a <= b for a, b in zip(grown, grown[1:], strict=False))  # the map only grows


def test_latency_percentiles_by_hand() -> None:
    p = latency_percentiles([0.001, 0.002, 0.003, 0.004, 0.010])
    assert p == pytest.approx({"latency_ms/p50": 3.0, "latency_ms/p95": 8.8, "latency_ms/max": 10.0})


def test_sequential_needs_the_whole_earlier_map() -> None:
    cfg = compose("eval", ["data=synthetic_tiny", "eval.protocol=sequential"])
    with pytest.raises(ConfigError, match="eval.db_size=all"):
        run_eval(cfg)


def test_sequential_eval_exact_index_equals_dense(tmp_path: Path) -> None:
    outs = {}
    for index in ("dense", "exact"):
        out = tmp_path / index
        cfg = compose(
            "eval",
            [
                "data=synthetic_tiny", "feature=thumbnail", "eval.db_size=all", "eval.protocol=sequential",
                f"index={index}", "methods=[lcdicd]", f"output_dir={out}", "eval.progress=false",
                "eval.n_overlays=0",
            ],
        )  # fmt: skip
        metrics = run_eval(cfg)
        timings = metrics["methods"]["lcdicd"]["timings"]
        assert timings["latency_ms/p50"] <= timings["latency_ms/p95"] <= timings["latency_ms/max"]
        outs[index] = {f: (out / f).read_text() for f in ("table_b.csv", "per_object.csv")}
        outs[index]["lcd"] = metrics["methods"]["lcdicd"]["lcd"]
    assert outs["dense"] == outs["exact"]
