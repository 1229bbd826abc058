"""The ``speed`` timings on tiny sizes: rows per (D, M) with every stage, timing the detector's own search."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from lcdicd_zoo import speed
from lcdicd_zoo.data.format_v1 import ImageRecord
from lcdicd_zoo.detector import Query
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.fusion.pooling import MinPooling
from lcdicd_zoo.fusion.rank_fusion import HarmonicFusion
from lcdicd_zoo.models.lcdicd.detector import LCDICDDetector
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.retrieval.database import lcd_icd_scores
from lcdicd_zoo.speed import SpeedSettings

ROOT = Path(__file__).resolve().parents[1]
TINY = SpeedSettings(dims=(8, 16), sizes=(5, 20), hypotheses=3, width=32, height=24, repeats=2, threads=1)


def test_measure_gives_one_row_per_cell_with_every_stage() -> None:
    threads = torch.get_num_threads()
    seen: list[speed.SpeedRow] = []
    rows = speed.measure(TINY, on_row=seen.append)
    assert rows == seen and [(r.dim, r.size) for r in rows] == [(8, 5), (8, 20), (16, 5), (16, 20)]
    assert {r.index for r in rows} == {"dense"} and all(
        r.recall is None and r.entries == 6 * r.size for r in rows
    )
    assert speed.STAGES == ("lcd", "ranks", "fusion", "icd")
    for r in rows:
        times = [getattr(r, s) for s in speed.STAGES]
        assert r.queries == 2 and all(t > 0 and math.isfinite(t) for t in times)
        assert r.ratio == pytest.approx((r.lcd + r.icd) / r.lcd) and r.ratio > 1
    assert torch.get_num_threads() == threads  # speed.threads is undone afterwards
    table = speed.format_table(TINY, rows).splitlines()
    assert "Y = 3, query 32x24" in table[0] and table[1].startswith("| index | D | M | entries | build s")
    assert [line.split(" | ")[2] for line in table[3:]] == ["5", "20", "5", "20"]


def test_measure_times_the_stage_functions(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every query, warm-up included, goes through the three stage functions checked below."""
    calls: dict[str, int] = {}
    for name in ("lcd_stage", "rank_stage", "loc_stage"):
        original = getattr(speed, name)

        def counted(*args, _name=name, _fn=original, **kwargs):  # noqa: ANN002, ANN003
            calls[_name] = calls.get(_name, 0) + 1
            return _fn(*args, **kwargs)

        monkeypatch.setattr(speed, name, counted)
    speed.measure_cell(TINY, 8, 5)
    assert calls == dict.fromkeys(("lcd_stage", "rank_stage", "loc_stage"), speed.WARMUP + 2)


class _GivenFeatures(FeatureExtractor):
    """Returns fixed part features whatever the crops: the detector then searches speed's queries."""

    input_size = (4, 4)

    def __init__(self, feats: torch.Tensor) -> None:
        super().__init__()
        self.feats, self.dim = feats, feats.shape[1]

    def fingerprint(self) -> dict:
        return {"given": True}

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        return self.feats


@pytest.mark.parametrize(("distance", "rank_method"), [("exact", "count"), ("mm", "sort")])
def test_timed_stages_are_the_detectors_search(distance: str, rank_method: str) -> None:
    """Hypotheses, ranks and LoC of the timed stages equal the library's search and LCDICDDetector.predict
    on the same features (so the timings are of that code, not of a copy that could drift)."""
    settings = SpeedSettings(
        dims=(16,), sizes=(12,), hypotheses=3, width=32, height=24, repeats=2, distance=distance,
        rank_method=rank_method,
    )  # fmt: skip
    db, queries = speed.synthetic_map(settings, 16, 12)
    boxes = speed.query_boxes(settings)
    assert torch.equal(boxes, Grid5Proposals()(32, 24))
    for i, q in enumerate(queries):
        index = speed.default_indexes(settings)["dense"]()
        index.build(db)
        found = speed.lcd_stage(q, index, settings)
        ranks = speed.rank_stage(found, index, settings)
        loc = speed.loc_stage(boxes, found, ranks, settings)
        ref = lcd_icd_scores(q, db, n_hypotheses=3, rank_method=rank_method, distance=distance)
        assert torch.equal(found.hypothesis_ids, ref.hypothesis_ids) and torch.equal(ranks, ref.ranks)

        det = LCDICDDetector(
            Grid5Proposals(), _GivenFeatures(q), HarmonicFusion(), MinPooling(), n_hypotheses=3,
            distance=distance, rank_method=rank_method, progress=False,
        )  # fmt: skip
        det.database = db
        det.index.build(db)
        record = ImageRecord(100 + i, f"q/{i}.png", 32, 24, "WI", None, "query")
        pred = det.predict(Query(record, torch.zeros(3, 24, 32), db.ids, None))
        assert torch.equal(pred.hypothesis_ids, found.hypothesis_ids) and torch.equal(pred.loc, loc.float())


def test_every_index_in_one_run_with_recall_against_exact() -> None:
    settings = SpeedSettings(dims=(8,), sizes=(60,), hypotheses=3, width=32, height=24, repeats=2, views=5)
    pytest.importorskip("faiss", reason="faiss-cpu not installed")
    from lcdicd_zoo.retrieval.index import ExactIndex, FaissIndex

    indexes = {
        "exact": ExactIndex,
        "faiss_flat": lambda: FaissIndex("flat", depth=360),  # the whole map listed: exact hypotheses
        "faiss_hnsw": lambda: FaissIndex("hnsw", depth=20),
    }
    rows = speed.measure(settings, indexes=indexes)
    assert [r.index for r in rows] == list(indexes)
    assert rows[0].recall is None and rows[1].recall == 1.0 and 0 <= rows[2].recall <= 1
    assert all(r.build_s >= 0 and r.memory_mb > 0 for r in rows)
    assert rows[1].memory_mb > rows[0].memory_mb  # faiss keeps its own copy of the vectors


def test_bad_settings_are_config_errors() -> None:
    with pytest.raises(ConfigError, match="speed.distance='cosine'"):
        SpeedSettings(distance="cosine")
    with pytest.raises(ConfigError, match=r"speed.sizes=\[\]"):
        SpeedSettings(sizes=())
    with pytest.raises(ConfigError, match="speed.repeats=-1: must be >= 0"):
        SpeedSettings(repeats=-1)


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_speed_command_prints_the_table(tmp_path: Path) -> None:
    r = _run(
        "-m", "lcdicd_zoo", "speed", "speed.dims=[8]", "speed.sizes=[5,10]", "speed.repeats=1",
        "speed.width=32", "speed.height=24", f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert [line for line in r.stdout.splitlines() if line.startswith("| dense | 8 |")][1].startswith(
        "| dense | 8 | 10 |"
    )
    r = _run("-m", "lcdicd_zoo", "speed", "speed.rank_method=bogus", cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr == "error: speed.rank_method: expected one of 'sort', 'count', got 'bogus'\n"


def test_protocol_timing_script_runs(tmp_path: Path) -> None:
    """``benchmarks/protocol_speed.py`` lives outside the package; this keeps it importing and running."""
    r = _run(str(ROOT / "benchmarks" / "protocol_speed.py"), "--queries", "3", "--threads", "1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "paper-like" in r.stdout and "LCD metrics" in r.stdout
