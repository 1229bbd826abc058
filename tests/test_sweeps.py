"""The designed ablation: its arms, the comparison table and the stage-1 choice of the best options."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from helpers import compose

from lcdicd_zoo.cli import config_dir
from lcdicd_zoo.evaluation.reports.sweeps import (
    best_per_axis,
    comparison_table,
    mean_accuracy,
    stage2_overrides,
    training_minutes,
    write_best,
)

PAPER = {"proposal": "grid5", "feature": "generic_ae", "fusion": "harmonic", "pooling": "min"}


def job(arm: str, accuracy: float, r1: float = 10.0, training: dict[str, float] | None = None, **axes: str):
    """A stage-1 job's metrics.json with every top-X accuracy equal to ``accuracy`` (two X, two θ)."""
    choices = {**PAPER, **axes, "ablation_arm": arm}
    acc = {x: {"0.5": accuracy, "0.25": accuracy} for x in ("5", "20")}
    timings = {"predict_ms_per_query": 3.0, **{f"training_s/{k}": v for k, v in (training or {}).items()}}
    return {
        "benchmark": {"name": "toy"},
        "choices": choices,
        "methods": {
            "lcdicd": {
                "topx": {
                    "mode": "coverage",
                    "thresholds": [0.5, 0.25],
                    "fractions": [5, 20],
                    "accuracy": acc,
                },
                "lcd": {"recall_at": {"1": r1, "5": 2 * r1}},
                "pixels": {"auroc": 0.5},
                "timings": timings,
            }
        },
    }


def stage1() -> list[dict]:
    return [
        job("paper", 20.0, training={"generic_ae": 90.0}),
        job("proposal_dense", 30.0, proposal="dense", training={"generic_ae": 90.0}),
        job("proposal_regions", 10.0, proposal="regions", training={"generic_ae": 90.0}),
        job("proposal_gt_oracle", 90.0, proposal="gt", training={"generic_ae": 90.0}),
        job("feature_hog", 25.0, feature="hog"),
        job("feature_thumbnail", 24.0, feature="thumbnail"),
        job("fusion_min", 20.0, fusion="min", training={"generic_ae": 90.0}),
        job("pooling_mean", 5.0, pooling="mean", training={"generic_ae": 90.0}),
    ]


def test_best_per_axis_picks_two_per_axis_and_never_the_oracle():
    """Hand-worked: proposal candidates gt (90, an oracle: skipped), dense 30, paper's grid5 20,
    regions 10 -> [dense, grid5]; feature hog 25, thumbnail 24, paper 20 -> [hog, thumbnail];
    fusion paper harmonic 20 ties min 20 -> the earlier job (paper) first -> [harmonic, min];
    pooling paper min 20, mean 5 -> [min, mean]."""
    best = best_per_axis(stage1(), n=2)
    assert best == {
        "proposal": ["dense", "grid5"],
        "fusion": ["harmonic", "min"],
        "pooling": ["min", "mean"],
        "feature": ["hog", "thumbnail"],
    }
    assert stage2_overrides(best) == (
        "proposal=dense,grid5 fusion=harmonic,min pooling=min,mean feature=hog,thumbnail"
    )


def test_best_per_axis_ignores_a_job_that_changes_two_axes():
    """A row with dense proposals AND hog (60) is no one-factor arm: the choice stays as above."""
    jobs = [*stage1(), job("x", 60.0, proposal="dense", feature="hog")]
    assert best_per_axis(jobs)["proposal"] == ["dense", "grid5"]
    assert best_per_axis(jobs)["feature"] == ["hog", "thumbnail"]


def test_best_per_axis_needs_one_paper_arm():
    with pytest.raises(ValueError, match="exactly one `paper` arm"):
        best_per_axis(stage1()[1:])


def test_mean_accuracy_and_training_minutes():
    """mean over 2 X x 2 θ of (10, 20; 30, 40) = 25; training 90 s + 30 s = 2 min; none = 0."""
    res = job("paper", 0.0)["methods"]["lcdicd"]
    res["topx"]["accuracy"] = {"5": {"0.5": 10.0, "0.25": 20.0}, "20": {"0.5": 30.0, "0.25": 40.0}}
    assert mean_accuracy(res) == 25.0
    res["timings"].update({"training_s/generic_ae": 90.0, "training_s/bow_vocab": 30.0})
    assert training_minutes(res) == 2.0
    assert training_minutes(job("feature_hog", 1.0)["methods"]["lcdicd"]) == 0.0


def test_comparison_table_columns_and_rows():
    table = comparison_table(stage1()[:2])
    assert table.columns[0] == "arm"
    assert table.columns[-5:] == ["LCD R@1", "LCD R@5", "AUROC", "ms/query", "training min"]
    assert table.rows[1][:5] == ["proposal_dense", "dense", "harmonic", "min", "generic_ae"]
    assert table.rows[1][-5:] == [10.0, 20.0, "0.500", 3.0, 1.5]


def test_write_best_reads_a_sweep_folder(tmp_path: Path):
    for i, m in enumerate(stage1()):
        (tmp_path / str(i)).mkdir()
        (tmp_path / str(i) / "metrics.json").write_text(json.dumps(m), encoding="utf-8")
    text = write_best(tmp_path).read_text(encoding="utf-8")
    assert "proposal: dense, grid5" in text
    assert "+experiment=ablation_best proposal=dense,grid5 " in text


def test_every_arm_changes_at_most_one_axis_of_the_paper_config():
    """Each file of conf/ablation_arm/ composes with +experiment=ablation and differs from the paper's
    configuration in exactly one axis (`paper` in none); every option of every axis has an arm."""
    arms = sorted(p.stem for p in (Path(config_dir()) / "ablation_arm").glob("*.yaml"))
    seen: dict[str, set[str]] = {g: set() for g in PAPER}
    for arm in arms:
        cfg = compose("eval", ["+experiment=ablation", f"+ablation_arm={arm}"], return_hydra_config=True)
        choices = cfg.hydra.runtime.choices
        changed = {g: choices[g] for g in PAPER if choices[g] != PAPER[g]}
        assert len(changed) == (0 if arm == "paper" else 1), (arm, changed)
        for g, opt in changed.items():
            assert arm.startswith(f"{g}_{opt}"), arm
            seen[g].add(opt)
    for g in PAPER:
        options = {p.stem for p in (Path(config_dir()) / g).glob("*.yaml")} - {PAPER[g]}
        assert seen[g] == options, (g, options - seen[g])
    swept = compose("eval", ["+experiment=ablation"], return_hydra_config=True)
    assert sorted(str(swept.hydra.sweeper.params["+ablation_arm"]).split(",")) == arms


def test_stage2_crosses_two_real_options_per_axis():
    """``+experiment=ablation_best`` sweeps two options of each axis (2^4 = 16 combinations), each an
    existing config-group option, never the oracle ``proposal=gt``; and the best configuration's card
    (``zoo_lcdicd_best``) is one of those combinations."""
    cfg = compose("eval", ["+experiment=ablation_best"], return_hydra_config=True)
    params = {k: str(v).split(",") for k, v in cfg.hydra.sweeper.params.items()}
    assert sorted(params) == sorted(PAPER)
    for group, options in params.items():
        assert len(options) == len(set(options)) == 2, (group, options)
        for opt in options:
            assert (Path(config_dir()) / group / f"{opt}.yaml").is_file(), (group, opt)
    assert "gt" not in params["proposal"]
    best = compose("eval", ["+experiment=zoo_lcdicd_best"], return_hydra_config=True).hydra.runtime.choices
    for group, options in params.items():
        assert best[group] in options, (group, best[group], options)
