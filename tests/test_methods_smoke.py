"""Every method under conf/method/ runs end to end on the tiny preset, in both settings (anomalib style).

Shrunk to stay fast: 4 queries, one-epoch AEs, k = 2 cluster AEs, a 256-patch bank from 5,000
candidates, one-epoch siamese networks at 48 x 64. The engine validates every LoC map (shape,
finite); here each method's metrics must be there and sane.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import compose

from lcdicd_zoo.cli import config_dir
from lcdicd_zoo.commands.eval import run as run_eval
from lcdicd_zoo.detector import SETTINGS

METHODS = sorted(p.stem for p in (config_dir() / "method").glob("*.yaml"))
FAST = [
    "data=synthetic_tiny",
    "eval.db_size=all",
    "eval.max_queries=4",
    "eval.n_overlays=0",
    "eval.progress=false",
    "eval.temporal.enabled=true",  # every method's swapped pair too (gt_viewpoint) or its reason
    "generic_ae.max_epochs=1",
    "ae_baseline.k=2",
    "ae_baseline.budget.kind=epochs",
    "ae_baseline.budget.epochs=1",
    "ae_baseline.init=scratch",
    "method.patch_knn.bank_size=256",
    "method.patch_knn.max_candidates=5000",
    *(
        f"{m}.{k}"
        for m in ("fc_siam_diff", "fc_siam_conc", "siam_resnet")
        for k in ("max_epochs=1", "input_size=[48,64]")
    ),
]


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("smoke_cache")


def test_the_smoke_test_covers_the_new_baselines() -> None:
    assert set(METHODS) >= {
        "lcdicd", "ae_baseline", "random", "oracle", "pixel_diff", "aligned_diff", "ssim_diff",
        "feature_diff", "patch_knn", "cva", "pca_kmeans", "fc_siam_diff", "fc_siam_conc", "siam_resnet",
    }  # fmt: skip


@pytest.mark.parametrize("setting", SETTINGS)
@pytest.mark.parametrize("method", METHODS)
def test_every_method_runs_on_the_tiny_preset(
    method: str, setting: str, cache: Path, tmp_path: Path, monkeypatch
) -> None:
    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(cache))
    out = tmp_path / "run"
    cfg = compose("eval", [*FAST, f"methods=[{method}]", f"eval.setting={setting}", f"output_dir={out}"])
    m = run_eval(cfg)["methods"][method]
    assert m["topx"]["n_queries"] == 4 and 0 <= m["topx"]["accuracy"]["20"]["0.5"] <= 100
    assert 0 <= m["pixels"]["auroc"] <= 1 and m["timings"]["predict_ms_per_query"] > 0
    retrieves = method in {
        "lcdicd",
        "pixel_diff",
        "aligned_diff",
        "ssim_diff",
        "feature_diff",
        "cva",
        "pca_kmeans",
        "fc_siam_diff",
        "fc_siam_conc",
        "siam_resnet",
    }
    assert (m["lcd"] is not None) == (retrieves and setting == "simultaneous")
    if cfg.method[method].get("registration") is not None:
        # one registration per compared reference (the GT one, or each of the retrieval.top
        # hypotheses), each counted in metrics.json by outcome
        per_query = 1 if setting == "gt_viewpoint" else cfg.retrieval.top
        assert sum(m["diagnostics"]["registration"].values()) == 4 * per_query
    else:
        assert "diagnostics" not in m
    assert (out / "metrics.json").is_file() and (out / "table_b.md").is_file()
    # temporal consistency: measured for the methods that compare a query with one given reference,
    # in gt_viewpoint only; every other method says why it was not
    swaps = retrieves and method != "lcdicd" or method == "random"
    if setting == "gt_viewpoint" and swaps:
        t = m["temporal"]
        assert t["pairs"] + t["uncovered_pairs"] == 4 and 0 <= t["iou"] <= 1, t
        assert 0 <= t["auroc_swapped"] <= 1
    else:
        assert set(m["temporal"]) == {"skipped"}
