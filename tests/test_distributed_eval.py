"""eval with trainer.devices=2 trainer.strategy=ddp (2 CPU processes, gloo) on the tiny preset gives
the same numbers as one process (at the same thread count): queries sharded, answers gathered on
rank 0 for the protocol."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

COMMON = [
    "data=synthetic_tiny", "feature=thumbnail", "eval.db_size=all", "methods=[lcdicd,random,oracle]",
    "eval.progress=false", "eval.n_overlays=0", "index=exact",
]  # fmt: skip


def _eval(out: Path, *extra: str) -> subprocess.CompletedProcess:
    args = [
        sys.executable,
        "-m",
        "lcdicd_zoo",
        "eval",
        *COMMON,
        *extra,
        f"output_dir={out}",
        f"hydra.run.dir={out}",
    ]
    # one thread per process in both runs: Lightning gives each DDP process cpu_count / devices threads,
    # and a different thread count may change float reductions in the last bit (pixel AP at 1e-17)
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    return subprocess.run(args, cwd=out.parent, capture_output=True, text=True, timeout=600, env=env)


def _numbers(out: Path) -> dict:
    metrics = json.loads((out / "metrics.json").read_text())
    kept = {m: {k: v for k, v in r.items() if k != "timings"} for m, r in metrics["methods"].items()}
    return {"methods": kept, **{f: (out / f).read_text() for f in ("table_b.csv", "per_object.csv")}}


@pytest.mark.slow
def test_ddp_eval_on_two_cpu_processes_equals_one_process(tmp_path: Path) -> None:
    one = _eval(tmp_path / "one")
    assert one.returncode == 0, one.stderr[-2000:]
    two = _eval(tmp_path / "two", "trainer.devices=2", "trainer.strategy=ddp")
    assert two.returncode == 0, two.stderr[-2000:]
    assert "GLOBAL_RANK: 1" in two.stderr + two.stdout  # a second process really ran
    assert _numbers(tmp_path / "one") == _numbers(tmp_path / "two")
    assert two.stdout.count("outputs:") == 1  # only rank 0 writes and prints the reports
