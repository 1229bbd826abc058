"""``eval`` on converted benchmarks: the field's metrics with masks, and an LCD-only benchmark."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from helpers import compose
from test_convert import _grey, convert, make_nclt, make_pairs

from lcdicd_zoo.commands.eval import run as run_eval
from lcdicd_zoo.errors import ConfigError


def _eval(tmp_path: Path, root: Path, *overrides: str) -> dict:
    out = tmp_path / "eval"
    cfg = compose(
        "eval",
        [
            "data=folder",
            f"data.root={root}",
            "eval.db_size=all",
            "eval.progress=false",
            f"output_dir={out}",
            *overrides,
        ],
    )
    run_eval(cfg)
    return json.loads((out / "metrics.json").read_text())


def test_field_metrics_with_masks(tmp_path: Path) -> None:
    """Both queries changed; the oracle (the masks themselves) scores 1 everywhere, mask AP included;
    the tables say which convention each holds."""
    make_pairs(tmp_path / "src")
    m = np.zeros((30, 40))
    m[10:14, 10:20] = 255
    _grey(tmp_path / "src" / "mask" / "b.png", m)
    convert("pairs", tmp_path / "src", tmp_path / "bench")
    metrics = _eval(tmp_path, tmp_path / "bench", "methods=[random,oracle]")
    oracle = metrics["methods"]["oracle"]["field"]
    assert oracle["pixels"]["global"] == pytest.approx({"precision": 1, "recall": 1, "f1": 1, "iou": 1})
    assert oracle["pixels"]["per_image"]["f1"] == pytest.approx(1.0)
    assert oracle["pixels"]["f1max_global"]["f1"] == pytest.approx(1.0)
    assert oracle["aupro"]["aupro"] == pytest.approx(1.0) and oracle["aupro"]["n_regions"] == 4
    assert oracle["ap"]["box_ap"] == pytest.approx(1.0) and oracle["ap"]["mask_ap"] == pytest.approx(1.0)
    random = metrics["methods"]["random"]["field"]
    assert random["ap"]["box_ap"] < 0.5 and random["aupro"]["aupro"] < 0.5
    report = (tmp_path / "eval" / "report.md").read_text()
    assert "dataset-global confusion matrix (as open-cd / torchange)" in report
    assert "per-image mean, 0/0 = 0 (as C-3PO)" in report and "box AP@0.5 and mask AP@0.5" in report
    assert "against GT regions (segmentation where given, else box)" in report
    assert metrics["protocol"]["field"]["tau"] == 0.5


def test_lcd_only_benchmark_scores_lcd_alone(tmp_path: Path) -> None:
    make_nclt(tmp_path / "src")
    convert("nclt", tmp_path / "src", tmp_path / "bench")
    metrics = _eval(
        tmp_path, tmp_path / "bench", "methods=[lcdicd]", "feature=thumbnail", "eval.n_hypotheses=2"
    )
    lcd = metrics["methods"]["lcdicd"]
    assert lcd["topx"] is None and lcd["field"] is None and lcd["lcd"]["n_queries"] == 1
    assert metrics["benchmark"]["changes_annotated"] is False
    assert not (tmp_path / "eval" / "table_b.md").exists()
    assert "LCD: recall@K" in (tmp_path / "eval" / "report.md").read_text()
    with pytest.raises(ConfigError, match=r"LCD-only benchmark.*do not retrieve: \['random'\]"):
        _eval(tmp_path, tmp_path / "bench", "methods=[lcdicd,random]", "feature=thumbnail")
