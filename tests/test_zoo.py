"""Zoo cards: every metafile's Config composes, and ``zoo`` rewrites the cards from real runs."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from helpers import compose

from lcdicd_zoo.zoo import RESULTS_START, load_cards

ROOT = Path(__file__).resolve().parents[1]
CARDS = load_cards(ROOT / "baselines")


def test_every_card_is_listed() -> None:
    assert {c.name for c in CARDS} >= {"random", "oracle"}


@pytest.mark.parametrize("card", CARDS, ids=lambda c: c.name)
def test_card_config_composes_and_runs_its_method(card) -> None:
    cfg = compose("eval", [f"+experiment={card.experiment}"])
    assert card.method in cfg.methods and card.method in cfg.method
    assert (ROOT / card.model["Config"]).is_file()
    assert RESULTS_START in (card.folder / "README.md").read_text()


def test_zoo_command_rewrites_cards_from_runs(tmp_path: Path) -> None:
    root = tmp_path / "baselines"
    shutil.copytree(ROOT / "baselines", root)
    env = {**os.environ, "LCDICD_ZOO_CACHE": str(tmp_path / "cache")}
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "lcdicd_zoo",
            "zoo",
            f"zoo.root={root}",
            "zoo.cards=[random,oracle]",
            "zoo.overrides=['data=synthetic_tiny','eval.db_size=all']",
            f"hydra.run.dir={tmp_path / 'out'}",
        ],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    oracle = yaml.safe_load((root / "oracle" / "metafile.yml").read_text())["Models"][0]
    metrics = oracle["Results"][0]["Metrics"]
    assert metrics["top-20% cov>=25%"] == 100.0 and metrics["pixel AUROC"] == 1.0
    assert "data=synthetic_tiny" in oracle["Metadata"]["Command"]
    random = yaml.safe_load((root / "random" / "metafile.yml").read_text())["Models"][0]
    assert random["Results"][0]["Metrics"]["top-20% cov>=25%"] < 60
    assert "| top-20% cov>=25%" not in (root / "random" / "README.md").read_text().split(RESULTS_START)[0]
    assert (root / "README.md").read_bytes() == (
        ROOT / "baselines" / "README.md"
    ).read_bytes()  # the leaderboard's
    assert "python -m lcdicd_zoo leaderboard" in r.stdout


def test_a_sweep_card_is_left_to_its_sweep(tmp_path: Path) -> None:
    """A metafile with ``Sweep:`` (Table A's card) is neither rerun by ``zoo`` nor in the leaderboard."""
    for name, extra in (("plain", {}), ("table", {"Sweep": "paper_table_a"})):
        (tmp_path / name).mkdir()
        meta = {**extra, "Models": [{"Name": name, "Method": "ae_baseline",
                                     "Config": f"conf/experiment/zoo_{name}.yaml"}]}  # fmt: skip
        (tmp_path / name / "metafile.yml").write_text(yaml.safe_dump(meta))
    assert [c.name for c in load_cards(tmp_path)] == ["plain"]
    assert "table_a" not in {c.name for c in CARDS}


def test_zoo_leaves_a_card_that_cannot_run_and_goes_on(tmp_path: Path) -> None:
    """On a benchmark without train images (the small hand-made folder has one, so here: the
    converted issue-25 fixture without train pairs), ``pixel_diff`` cannot run: one line says why,
    its card is left as it was, ``random`` is rewritten and the command exits 0."""
    from conftest import write_real_pairs

    from lcdicd_zoo.commands.convert import run as run_convert

    write_real_pairs(tmp_path / "src", train_pairs=False)
    bench = tmp_path / "bench"
    run_convert(compose("convert", ["converter=pairs", f"convert.src={tmp_path / 'src'}",
                                    f"convert.dst={bench}", f"output_dir={tmp_path / 'c'}"]))  # fmt: skip
    root = tmp_path / "baselines"
    shutil.copytree(ROOT / "baselines", root)
    r = subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "zoo", f"zoo.root={root}", "zoo.cards=[random,pixel_diff]",
         f"zoo.overrides=['data=folder','data.root={bench}','eval.db_size=all']",
         f"hydra.run.dir={tmp_path / 'out'}"],
        cwd=tmp_path, env={**os.environ, "LCDICD_ZOO_CACHE": str(tmp_path / "cache")},
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    (line,) = [ln for ln in r.stdout.splitlines() if ln.startswith("pixel_diff: not updated: ")]
    assert "exited 2: error: " in line and "has no 'train' images to learn from" in line
    assert (root / "pixel_diff" / "metafile.yml").read_bytes() == (
        ROOT / "baselines" / "pixel_diff" / "metafile.yml"
    ).read_bytes()
    assert "random: " in r.stdout and "metafile.yml updated" in r.stdout
