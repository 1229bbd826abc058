"""Two evals started at once on one empty cache both succeed with byte-identical tables, and leave one
complete entry of each kind (benchmark, both models, map features) and no temporary (the issue's case:
before, one failed and the cache stayed broken). Small models keep it short; the figures for the full
tiny config with 2 and 4 processes are in the hardening note."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

ARGS = [
    "eval", "data=synthetic_tiny", "eval.db_size=all", "eval.progress=false", "eval.n_overlays=0",
    "methods=[lcdicd,ae_baseline,random]", "trainer.enable_progress_bar=false",
    "generic_ae.max_epochs=2", "generic_ae.module.net.channels=[16,8,8]",
    "generic_ae.module.net.input_size=[32,32]",
    "ae_baseline.k=2", "ae_baseline.kmeans.n_init=1",
    "ae_baseline.budget.kind=epochs", "ae_baseline.budget.epochs=2", "ae_baseline.init=scratch",
    "ae_baseline.module.net.channels=[16,8,8]", "ae_baseline.module.net.input_size=[32,32]",
]  # fmt: skip


def test_two_evals_at_once_on_an_empty_cache(tmp_path: Path) -> None:
    env = {**os.environ, "LCDICD_ZOO_CACHE": str(tmp_path / "cache")}
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "lcdicd_zoo", *ARGS, f"hydra.run.dir={tmp_path / f'run{i}'}"],
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        for i in range(2)
    ]
    deadline = time.monotonic() + 600
    outs = [p.communicate(timeout=max(1, deadline - time.monotonic())) for p in procs]
    for p, (_, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err[-3000:]
        assert "Traceback" not in err
    for name in ("table_b.csv", "table_b.md", "per_object.csv"):
        assert (tmp_path / "run0" / name).read_bytes() == (tmp_path / "run1" / name).read_bytes(), name
    cache = tmp_path / "cache"
    for area in ("synthetic", "models/generic_ae", "models/ae_baseline", "features"):
        entries = [p for p in (cache / area).iterdir() if not p.name.startswith(".")]
        assert len(entries) == 1 and (entries[0] / "manifest.json").is_file(), (area, entries)
    # one process built each entry, the other waited for it and found it (one of them says so)
    assert any("another process is building" in out + err for out, err in outs)
