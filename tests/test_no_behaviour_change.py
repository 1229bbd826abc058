"""The reshaping changed no result: the tiny eval reproduces, byte for byte, what main gave before it.

``tests/golden/tiny_eval/`` holds ``table_b.csv``, ``table_b.md``, ``per_object.csv`` and the
``metrics.json`` of ``python -m lcdicd_zoo eval data=synthetic_tiny eval.db_size=all`` run on main
at a66d4a8 (before the reshaping; the AE baseline's budget and init then: ``PAPER_AE``), less what
legitimately differs between runs (timings, paths; the composed config and group choices, whose
layout the reshaping changed by design; whether the benchmark came from the cache). Training is
seeded and deterministic on CPU, so the same library versions give the same bytes; under other
versions of torch & co. bit-identity is not expected, and the test says so.
"""

from __future__ import annotations

import json
from importlib.metadata import version
from pathlib import Path

import pytest
import torch
from compare_eval_outputs import _strip
from helpers import compose

from lcdicd_zoo.commands.eval import run as run_eval

GOLDEN = Path(__file__).parent / "golden" / "tiny_eval"
EXACT = ("table_b.csv", "table_b.md", "per_object.csv")
#: the AE baseline's budget and init when the golden files were made (the paper's; the defaults since
#: differ: README, "Table A")
PAPER_AE = ["ae_baseline.budget.kind=epochs", "ae_baseline.budget.epochs=12", "ae_baseline.init=scratch"]


def _comparable(metrics: dict, run_dir: Path) -> dict:
    kept = {k: v for k, v in metrics.items() if k not in ("config", "choices", "environment")}
    kept = _strip(kept, (str(run_dir),))
    kept["benchmark"].pop("generated", None)
    return kept


@pytest.mark.slow
def test_tiny_eval_is_byte_identical_to_main_before_the_reshaping(tmp_path: Path, monkeypatch) -> None:
    golden = json.loads((GOLDEN / "metrics.json").read_text())
    here = {name: version(name) for name in golden["packages"]}
    if here != golden["packages"] or torch.get_num_threads() != golden["torch_threads"]:
        pytest.skip(f"golden made with {golden['packages']}, {golden['torch_threads']} threads; here {here}")
    monkeypatch.setenv("LCDICD_ZOO_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "run"
    cfg = compose(
        "eval",
        ["data=synthetic_tiny", "eval.db_size=all", "eval.progress=false", f"output_dir={out}", *PAPER_AE],
    )
    run_eval(cfg)
    for name in EXACT:
        assert (out / name).read_bytes() == (GOLDEN / name).read_bytes(), name
    got = _comparable(json.loads((out / "metrics.json").read_text()), out)
    want = golden["metrics"]
    want["benchmark"].pop("generated", None)
    assert got == want
