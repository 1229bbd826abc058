"""The Table A sweep on the tiny preset: six jobs (k 1/5/10/15 generic, 1/10 season-specific), one table."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path


def test_table_a_sweep_on_tiny(tmp_path: Path) -> None:
    env = {**os.environ, "LCDICD_ZOO_CACHE": str(tmp_path / "cache")}
    sweep = tmp_path / "sweep"
    r = subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "eval", "+experiment=paper_table_a", "data=synthetic_tiny",
         "eval.db_size=all", "ae_baseline.module.net.input_size=[32,32]",
         "ae_baseline.budget.kind=epochs", "ae_baseline.budget.epochs=1", "ae_baseline.init=scratch",
         "ae_baseline.kmeans.n_init=2", "eval.progress=false", "eval.n_overlays=0",
         "eval.pixel_metrics=false", f"hydra.sweep.dir={sweep}"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    with (sweep / "table_a.csv").open() as f:
        rows = list(csv.reader(f))
    assert rows[0] == [
        "top-X", "generic, k=1", "generic, k=5", "generic, k=10", "generic, k=15",
        "season-specific, k=1", "season-specific, k=10",
    ]  # fmt: skip
    assert [row[0] for row in rows[1:]] == ["5%", "10%", "15%", "20%"]
    values = [float(v) for row in rows[1:] for v in row[1:]]
    assert all(0.0 <= v <= 100.0 for v in values)
    assert (sweep / "table_a_25.md").is_file()  # the second threshold gets its own table
    # each job ran in the GT-viewpoint setting with the GT reference's cluster
    assert "gt_viewpoint" in (sweep / "table_a.md").read_text()
