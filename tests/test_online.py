"""The online SLAM map (lcdicd_zoo.online): a query equals the offline detector's predict on the same
map; add/query_and_add grow it; save/load round-trips and refuses another config; the README example runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import torch

from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.detector import Query
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.online import SLAMMap

TINY = ["data=synthetic_tiny", "feature=thumbnail"]


@pytest.fixture(scope="module")
def slam_exact() -> SLAMMap:
    return SLAMMap.from_config([*TINY, "index=exact"])


@pytest.mark.parametrize("index", ["dense", "exact"])
def test_query_equals_offline_predict(index: str) -> None:
    slam = SLAMMap.from_config([*TINY, f"index={index}"])
    bench = slam.benchmark
    maps = sorted(r.id for r in bench.by_role("map"))
    for mid in maps:
        assert slam.add(bench.load_image(mid), meta=mid) == len(slam.meta) - 1
    offline = SLAMMap.from_config([*TINY, f"index={index}"]).detector
    from lcdicd_zoo.retrieval.database import FeatureDatabase

    db = slam.detector.index.database
    offline.index.build(FeatureDatabase(db.ids.clone(), db.feats.clone()))
    for q in bench.by_role("query")[:4]:
        image = to_tensor(bench.load_image(q.id))
        got = slam.query(image, k=5)
        ref = offline.n_hypotheses
        offline.n_hypotheses = 5
        pred = offline.predict(Query(q, image, db.ids.clone(), None))
        offline.n_hypotheses = ref
        assert torch.equal(got.hypotheses, pred.hypothesis_ids)
        assert torch.equal(got.scores, pred.hypothesis_scores) and torch.equal(got.loc, pred.loc)
        # the map ids are insertion order: the GT reference is usually found first
        assert set(got.timings) == {"features", "lcd", "icd"}


def test_empty_map_query_and_growth(slam_exact: SLAMMap, tmp_path: Path) -> None:
    slam = SLAMMap(slam_exact.detector, slam_exact.benchmark)
    slam.detector.index.database = None
    bench = slam.benchmark
    first = slam.query_and_add(bench.load_image(bench.images[0].id), meta={"f": 0})
    assert first.loc is None and first.hypotheses.numel() == 0 and slam.num_images == 1
    again = slam.query_and_add(bench.load_image(bench.images[0].id), meta={"f": 1})
    assert again.hypotheses.tolist() == [0] and again.scores[0].item() == 0.0 and slam.num_images == 2
    assert again.loc.shape == (bench.images[0].height, bench.images[0].width) and "add" in again.timings

    saved = slam.save(tmp_path / "map")
    slam.save(tmp_path / "map")  # overwriting is atomic too: no temporary folder is left behind
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map"]
    back = SLAMMap.load(saved, slam)
    assert back.num_images == 2 and back.meta == {0: {"f": 0}, 1: {"f": 1}}
    assert torch.equal(back.detector.index.database.feats, slam.detector.index.database.feats)
    assert back.add(bench.load_image(bench.images[1].id)) == 2  # ids continue after a load

    manifest = json.loads((saved / "manifest.json").read_text())
    assert manifest["format_version"] == 1 and manifest["proposal"]["_target_"].endswith("Grid5Proposals")
    with pytest.raises(ConfigError, match="built with proposal"):
        SLAMMap.load(saved, [*TINY, "proposal=full"])
    manifest["format_version"] = 99
    (saved / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ConfigError, match="format version 99"):
        SLAMMap.load(saved, slam)


def test_readme_slam_loop_example_runs(tmp_path: Path, monkeypatch, capsys) -> None:
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    code = re.search(r"<!-- slam-loop-example -->\s*```python\n(.*?)```", readme, re.S).group(1)
    assert len(code.strip().splitlines()) <= 15
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    assert "matches" in capsys.readouterr().out


@pytest.mark.parametrize("index", ["dense", "exact"])
def test_a_ragged_online_map_queries_saves_and_loads(index: str, tmp_path: Path) -> None:
    """proposal=regions with top_k = 40: every frame has its own part count; the grown map equals the
    offline ragged database, a query equals the offline predict, and save / load keeps the mask."""
    from lcdicd_zoo.retrieval.database import FeatureDatabase

    ragged = [*TINY, f"index={index}", "proposal=regions", "proposal.top_k=40"]  # 31 to 46 parts here
    slam = SLAMMap.from_config(ragged)
    bench = slam.benchmark
    maps = sorted(r.id for r in bench.by_role("map"))[:12]
    parts = []
    for mid in maps:
        slam.add(bench.load_image(mid), meta=mid)
        parts.append(slam.detector.encode(to_tensor(bench.load_image(mid)))[1])
    db = slam.detector.index.database
    expected = FeatureDatabase.from_parts(db.ids.clone(), parts)
    assert db.valid is not None and torch.equal(db.valid, expected.valid)
    assert torch.equal(db.feats, expected.feats)
    offline = SLAMMap.from_config(ragged).detector
    offline.index.build(expected)
    q = bench.by_role("query")[0]
    image = to_tensor(bench.load_image(q.id))
    got = slam.query(image, k=4)
    offline.n_hypotheses = 4
    pred = offline.predict(Query(q, image, db.ids.clone(), None))
    assert torch.equal(got.hypotheses, pred.hypothesis_ids) and torch.equal(got.loc, pred.loc)
    back = SLAMMap.load(slam.save(tmp_path / "map"), slam)
    assert torch.equal(back.detector.index.database.valid, expected.valid)
    assert torch.equal(back.query(image, k=4).loc, got.loc)
