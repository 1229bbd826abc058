"""The eval command and engine: outputs, head-to-head fairness, and refusal of bad detector output."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import torch
from helpers import compose

from lcdicd_zoo.commands.eval import run as run_eval
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import load_benchmark
from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.evaluation.inputs import ProtocolInputError
from lcdicd_zoo.evaluation.metrics.field_metrics import FieldSettings
from lcdicd_zoo.evaluation.protocol.engine import (
    EvalSettings,
    evaluate_method,
    plan_queries,
    sample_query_candidates,
    select_queries,
)
from lcdicd_zoo.evaluation.protocol.sequential import sequential_plan
from lcdicd_zoo.evaluation.protocol.temporal import TemporalSettings
from lcdicd_zoo.models.sanity.detector import OracleDetector, RandomDetector


def compose_eval(overrides: list[str]):
    return compose("eval", overrides)


def test_eval_on_folder_writes_every_report(small_benchmark: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    cfg = compose_eval(
        [
            "data=folder",
            f"data.root={small_benchmark}",
            "eval.db_size=all",
            f"output_dir={out}",
            "eval.save_loc=true",
            "methods=[random,oracle]",
            "eval.n_overlays=2",
            "eval.progress=false",
        ]
    )
    metrics = run_eval(cfg)
    assert set(metrics["methods"]) == {"random", "oracle"}
    with (out / "table_b.csv").open() as f:
        rows = list(csv.reader(f))
    assert rows[0] == [
        "top-X",
        "random, cov>=50%",
        "oracle, cov>=50%",
        "random, cov>=25%",
        "oracle, cov>=25%",
    ]
    assert [r[0] for r in rows[1:]] == ["5%", "10%", "15%", "20%"]
    with (out / "per_object.csv").open() as f:
        objects = list(csv.DictReader(f))
    assert len(objects) == 2 * 3  # one row per annotated object per method
    assert {o["category"] for o in objects} == {"car", "poster"} and "detected@20/0.5" in objects[0]
    saved = json.loads((out / "metrics.json").read_text())
    assert saved["seed"] == 0 and saved["environment"]["packages"]["torch"]
    assert saved["methods"]["oracle"]["timings"]["predict_ms_per_query"] >= 0
    assert saved["config"]["eval"]["db_size"] == "all"
    loc = np.load(out / "loc" / "oracle.npz")
    assert sorted(loc.files) == ["20", "21"] and loc["20"].shape == (30, 40) and loc["20"].dtype == np.float32
    assert int(loc["20"].sum()) == 230  # the oracle's two boxes (see test_methods_sanity)
    assert (out / "figures" / "accuracy_vs_x.png").is_file()
    assert len(list((out / "overlays").glob("query_*.png"))) == 2


def test_unknown_method_names_the_configured_ones(small_benchmark: Path, tmp_path: Path) -> None:
    cfg = compose_eval(
        ["data=folder", f"data.root={small_benchmark}", "methods=[random,nosuch]", f"output_dir={tmp_path}"]
    )
    with pytest.raises(ConfigError, match=r"unknown method 'nosuch'.*'oracle', .*'random', "):
        run_eval(cfg)


class ConstantDetector(ChangeDetector):
    name = "constant"

    def predict(self, query: Query) -> Prediction:
        return Prediction(loc=torch.full(query.image.shape[-2:], 0.5))


class BadDetector(ChangeDetector):
    """Answers ``value`` maps: NaN, inf, or a wrong shape (``shape``)."""

    def __init__(self, value: float = 0.0, shape: tuple[int, int] | None = None, retrieves: bool = False):
        self.value, self.shape, self.retrieves = value, shape, retrieves

    def predict(self, query: Query) -> Prediction:
        shape = self.shape or tuple(query.image.shape[-2:])
        hyps = torch.tensor([999_999]) if self.retrieves else None
        return Prediction(loc=torch.full(shape, self.value), hypothesis_ids=hyps)


def _run(det: ChangeDetector, bench, settings: EvalSettings, name: str = "m"):
    queries = select_queries(bench, settings.max_queries, settings.seed)
    candidates = sample_query_candidates(bench, queries, settings)
    return evaluate_method(name, det, bench, queries, candidates, settings, RunContext(), progress=False)


@pytest.mark.parametrize(
    ("det", "match"),
    [
        (BadDetector(float("nan")), r"method 'm': query 20: LoC map has non-finite values \(1200 NaN"),
        (BadDetector(float("inf")), r"query 20: LoC map has non-finite values \(0 NaN, 1200 inf"),
        (BadDetector(shape=(15, 20)), r"query 20: LoC map has shape \(15, 20\).*30x40"),
        (BadDetector(retrieves=True), r"query 20: hypotheses \[999999\] are not in the query's database"),
    ],
)
def test_bad_detector_output_is_refused(small_benchmark: Path, det: ChangeDetector, match: str) -> None:
    with pytest.raises(ProtocolInputError, match=match):
        _run(det, load_benchmark(small_benchmark), EvalSettings(db_size="all"))


def test_empty_query_set_is_refused(small_benchmark: Path) -> None:
    bench = load_benchmark(small_benchmark)
    bench.images = [im for im in bench.images if im.role != "query"]
    with pytest.raises(ProtocolInputError, match="no query images to evaluate"):
        select_queries(bench, None, 0)


def test_max_queries_is_a_seeded_subset(small_benchmark: Path) -> None:
    bench = load_benchmark(small_benchmark)
    assert select_queries(bench, None, 0) == [20, 21]
    picks = {tuple(select_queries(bench, 1, s)) for s in range(20)}
    assert picks == {(20,), (21,)}  # both possible, each a single sorted id


def test_plan_queries_is_select_then_sample_or_the_sequential_replay(tiny_benchmark) -> None:
    bench = tiny_benchmark
    settings = EvalSettings(db_size=20, max_queries=5, seed=3)
    queries = select_queries(bench, 5, 3)
    plan = plan_queries(bench, settings)
    assert plan.queries == queries and plan.map_ids is None and plan.skipped == []
    sampled = sample_query_candidates(bench, queries, settings)
    assert list(plan.candidates) == list(sampled)
    assert all(torch.equal(plan.candidates[q], sampled[q]) for q in queries)
    seq = plan_queries(bench, EvalSettings(db_size="all", max_queries=5, seed=3), "sequential")
    ref = sequential_plan(bench, queries)
    assert (seq.queries, seq.map_ids, seq.skipped) == (ref.queries, ref.map_ids, ref.skipped)
    assert all(torch.equal(seq.candidates[q], ref.candidates[q]) for q in ref.queries)


def test_settings_are_read_from_the_composed_config() -> None:
    from lcdicd_zoo.commands.eval import settings_from

    cfg = compose_eval(["eval.db_size=all", "eval.field.tau=0.3", "eval.temporal.top_fraction=0.1", "seed=7"])
    assert settings_from(cfg) == EvalSettings(
        db_size="all",
        fractions=(5.0, 10.0, 15.0, 20.0),
        thresholds=(0.5, 0.25),
        recall_at=(1, 5, 10),
        seed=7,
        field_metrics=FieldSettings(tau=0.3),
        temporal=TemporalSettings(top_fraction=0.1),
    )
    assert settings_from(compose_eval(["eval.db_size=50"])).db_size == 50


def test_constant_scores_like_random_not_like_oracle(tiny_benchmark) -> None:
    """Ties at the cut are broken by a seeded random order: a constant map selects a random set of
    cells, so its accuracy is random's in expectation and far below the oracle's."""
    settings = EvalSettings(db_size="all", pixel_metrics=False)
    acc = {
        name: _run(det, tiny_benchmark, settings, name).topx.accuracy
        for name, det in [
            ("constant", ConstantDetector()),
            ("random", RandomDetector(0)),
            ("oracle", OracleDetector()),
        ]
    }
    n = _run(ConstantDetector(), tiny_benchmark, settings).topx.n_objects
    for x in (10.0, 20.0):
        theta = 0.25
        # binomial spread of a detection rate over n objects, generously 4 sigma of p = 0.5
        assert abs(acc["constant"][x][theta] - acc["random"][x][theta]) <= 100 * 4 * (0.25 / n) ** 0.5
        assert acc["oracle"][x][theta] - acc["constant"][x][theta] >= 40


def test_oracle_is_perfect_once_the_cut_holds_every_box(tiny_benchmark) -> None:
    settings = EvalSettings(db_size="all", fractions=(5, 10, 15, 20, 30), pixel_metrics=False)
    res = _run(OracleDetector(), tiny_benchmark, settings).topx
    # cells touching a box, over all cells: once X exceeds this, every box cell is selected
    from lcdicd_zoo.data.boxes import box_mask
    from lcdicd_zoo.evaluation.protocol.cells import cell_scores

    box_cells = total = 0
    for q in tiny_benchmark.by_role("query"):
        m = box_mask(
            torch.tensor([a.bbox for a in tiny_benchmark.annotations_of(q.id)]).reshape(-1, 4),
            q.height,
            q.width,
        )
        cells = cell_scores(m.float(), 10)
        box_cells += int((cells > 0).sum())
        total += cells.numel()
    need = 100.0 * box_cells / total
    for x in settings.fractions:
        if x >= need + 1:
            assert res.accuracy[x][0.5] == 100.0 and res.accuracy[x][0.25] == 100.0
    assert any(x >= need + 1 for x in settings.fractions), f"tiny boxes cover {need:.1f}% of cells"


def test_eval_threads_sets_torch_and_opencv_threads() -> None:
    """``eval.threads=1``: one torch and one OpenCV thread for the run; 0 leaves both as they were."""
    import cv2

    from lcdicd_zoo.commands.eval import set_threads

    torch_before, cv_before = torch.get_num_threads(), cv2.getNumThreads()
    try:
        set_threads(0)
        assert (torch.get_num_threads(), cv2.getNumThreads()) == (torch_before, cv_before)
        set_threads(1)
        assert (torch.get_num_threads(), cv2.getNumThreads()) == (1, 1)
    finally:
        torch.set_num_threads(torch_before)
        cv2.setNumThreads(cv_before)
    assert compose("eval", ["eval.threads=1"]).eval.threads == 1 and compose("eval").eval.threads == 0


def test_learned_parts_are_read_from_the_composed_config() -> None:
    """The parts ``train_data=`` trains elsewhere are the trainable models conf/eval.yaml composes
    (``model@<name>``), in its order: every one but the AE baseline, which learns the evaluated map;
    a new ``model@`` line is found with no list to edit, and a node that only looks like one is not."""
    from omegaconf import open_dict

    from lcdicd_zoo.commands.eval import learned_parts

    cfg = compose_eval([])
    expected = [
        "generic_ae",
        "bow_vocab",
        "proposal_net",
        "place_net",
        "fc_siam_diff",
        "fc_siam_conc",
        "siam_resnet",
    ]
    assert learned_parts(cfg) == expected
    with open_dict(cfg):
        cfg.my_ae = dict(cfg.generic_ae, name="my_ae")  # a user's own model@my_ae
        cfg.not_a_model = {"_target_": "lcdicd_zoo.features.hog.HOGFeature", "name": "not_a_model"}
    assert learned_parts(cfg) == [*expected, "my_ae"]
