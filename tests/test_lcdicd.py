"""The LCD-ICD detector end to end: components composed, map cache, both settings, an extension."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from helpers import compose
from hydra.utils import instantiate
from omegaconf import OmegaConf

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import load_benchmark, write_image
from lcdicd_zoo.detector import Query
from lcdicd_zoo.features.thumbnail import ThumbnailFeature
from lcdicd_zoo.fusion.pooling import MinPooling
from lcdicd_zoo.fusion.rank_fusion import HarmonicFusion
from lcdicd_zoo.models.lcdicd.detector import LCDICDDetector
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.retrieval.map_index import encode_batch, encode_images

CONF = Path(__file__).resolve().parents[1] / "conf"


def _query(bench, qid: int, gt: bool, database: list[int] | None = None) -> Query:
    rec = bench.image(qid)
    img = torch.from_numpy(bench.load_image(rec)).permute(2, 0, 1).float() / 255
    db = torch.tensor(database if database is not None else sorted(r.id for r in bench.by_role("map")))
    return Query(rec, img, db, bench.reference_of(qid) if gt else None)


def _detector(tmp_path: Path, **kw) -> LCDICDDetector:
    feature = kw.pop("feature", ThumbnailFeature((8, 8)))
    return LCDICDDetector(
        Grid5Proposals(),
        feature,
        HarmonicFusion(),
        MinPooling(),
        progress=False,
        **kw,
    )


def test_config_composes_the_detector(tmp_path: Path) -> None:
    cfg = compose("eval", ["feature=thumbnail", "proposal=full", "fusion=arithmetic", "pooling=mean"])
    det = instantiate(cfg.method.lcdicd)
    assert isinstance(det, LCDICDDetector) and det.n_hypotheses == cfg.eval.n_hypotheses == 10
    assert (
        type(det.proposal).__name__ == "FullImageProposals"
        and type(det.feature).__name__ == "ThumbnailFeature"
    )
    assert type(det.fusion).__name__ == "ArithmeticFusion" and type(det.pooling).__name__ == "MeanPooling"
    assert det.weights.w_opr == 0.05 and type(det.index).__name__ == "DenseIndex"


def test_batched_encoding_equals_one_by_one(tiny_benchmark) -> None:
    ids = sorted(r.id for r in tiny_benchmark.by_role("map"))[:5]
    db = encode_images(
        tiny_benchmark, ids, Grid5Proposals(), ThumbnailFeature((8, 8)), batch_images=4, progress=False
    )
    assert db.feats.shape == (5, 6, 8 * 8 * 3) and db.ids.tolist() == ids
    for row, i in enumerate(ids):
        img = torch.from_numpy(tiny_benchmark.load_image(i)).permute(2, 0, 1).float()[None] / 255
        torch.testing.assert_close(
            db.feats[row], encode_batch(img, Grid5Proposals(), ThumbnailFeature((8, 8)))[0]
        )


def test_both_settings_and_the_map_cache(tiny_benchmark, tmp_path: Path) -> None:
    det = _detector(tmp_path, n_hypotheses=4)
    det.prepare(tiny_benchmark, RunContext(cache_dir=str(tmp_path)))
    assert not det.map_from_cache and len(list((tmp_path / "features").glob("map-*/features.pt"))) == 1
    qid = sorted(r.id for r in tiny_benchmark.by_role("query"))[0]
    rec = tiny_benchmark.image(qid)
    maps = sorted(r.id for r in tiny_benchmark.by_role("map"))
    db = [i for i in maps if i != tiny_benchmark.reference_of(qid)][:6] + [tiny_benchmark.reference_of(qid)]
    p = det.predict(_query(tiny_benchmark, qid, gt=False, database=db))
    assert p.loc.shape == (rec.height, rec.width) and len(p.hypothesis_ids) == 4
    assert set(p.hypothesis_ids.tolist()) <= set(db)  # only the query's database is searched
    assert torch.all(p.hypothesis_scores[:-1] <= p.hypothesis_scores[1:])  # best (lowest NBNN) first
    assert set(p.timings) == {"features", "lcd", "icd"}
    g = det.predict(_query(tiny_benchmark, qid, gt=True, database=db))
    assert g.hypothesis_ids.tolist() == [tiny_benchmark.reference_of(qid)]
    # ranks lie in [1, |D| * n]: so does the harmonic LoC
    assert 1 <= float(g.loc.min()) and float(g.loc.max()) <= len(db) * 6
    again = _detector(tmp_path, n_hypotheses=4)
    again.prepare(tiny_benchmark, RunContext(cache_dir=str(tmp_path)))
    assert again.map_from_cache and torch.equal(again.database.feats, det.database.feats)
    torch.testing.assert_close(again.predict(_query(tiny_benchmark, qid, gt=False, database=db)).loc, p.loc)


def _pasted_benchmark(root: Path) -> Path:
    """A map of the reference, 3 other-place images showing the changed scene (the query plus noise) and
    2 unrelated noise images; the query is the reference with a saturated patch pasted inside the
    bottom-right grid5 box only ([w/3, w] x [h/3, h], and the full image)."""
    rng = np.random.default_rng(0)
    w, h = 90, 60
    ref = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    query = ref.copy()
    query[45:58, 72:88] = [255, 0, 255]  # x in [72, 88) > 2w/3 = 60, y in [45, 58) > 2h/3 = 40
    images = [{"id": 1, "file_name": "ref.png", "role": "map", "place": 0, "session": "SU"}]
    write_image(root / "ref.png", ref)
    for i in range(5):
        if i < 3:
            noisy = query.astype(np.int16) + rng.integers(-3, 4, query.shape)
            distractor = np.clip(noisy, 0, 255).astype(np.uint8)
        else:
            distractor = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
        write_image(root / f"d{i}.png", distractor)
        images.append(
            {"id": 10 + i, "file_name": f"d{i}.png", "role": "map", "place": 1 + i, "session": "SU"}
        )
    write_image(root / "q.png", query)
    images.append({"id": 100, "file_name": "q.png", "role": "query", "place": 0, "session": "WI"})
    for im in images:
        im.update(width=w, height=h)
    data = {
        "info": {"name": "pasted", "version": "1"},
        "images": images,
        "categories": [{"id": 1, "name": "poster"}],
        "annotations": [{"id": 1, "image_id": 100, "category_id": 1, "bbox": [72, 45, 16, 13], "area": 208.0,
                         "iscrowd": 0, "change": "appeared"}],
        "pairs": [{"query_id": 100, "reference_id": 1}],
    }  # fmt: skip
    (root / "annotations.json").write_text(json.dumps(data))
    return root


def test_gt_viewpoint_puts_the_highest_loc_on_the_pasted_patch(tmp_path: Path) -> None:
    """With raw-pixel features, a part without the patch finds its exact twin in the reference: rank 1.
    A part holding it (the full image, the bottom-right box) is closer to the 3 noisy copies of the
    changed scene (3 x 6 parts, of which 3 x 2 hold the patch and lie closer than any reference part),
    so its rank is > 1. The bottom-right cell [60, 90) x [40, 60) is covered by those two boxes only,
    so the LoC maximum lies there, on the patch; every other pixel has some rank-1 box."""
    bench = load_benchmark(_pasted_benchmark(tmp_path / "b"))
    det = _detector(tmp_path, feature=ThumbnailFeature((12, 18), zero_mean=False, normalize=False))
    det.prepare(bench, RunContext(cache_dir=str(tmp_path)))
    loc = det.predict(_query(bench, 100, gt=True)).loc
    peak = loc == loc.max()
    assert float(loc.max()) > float(loc.min())
    assert bool(peak[45:58, 72:88].all())  # every patch pixel is at the maximum
    ys, xs = torch.nonzero(peak, as_tuple=True)
    assert int(xs.min()) >= 60 and int(ys.min()) >= 40  # and the maximum lies in the patch's cell only


def test_add_a_feature_extractor_from_a_temporary_package(tmp_path: Path) -> None:
    """The README's extension recipe: a class + a YAML on Hydra's search path, then eval feature=<yours>."""
    pkg = tmp_path / "mypkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "colorhist.py").write_text(
        '''import torch
from lcdicd_zoo.features import FeatureExtractor


class ColorHistogram(FeatureExtractor):
    """Per-channel intensity histogram of each crop (bins per channel), L1-normalised."""

    def __init__(self, bins: int = 8, size=(32, 32)):
        super().__init__()
        self.bins, self.input_size, self.dim = bins, tuple(size), 3 * bins

    def fingerprint(self):
        return {"name": "colorhist", "bins": self.bins, "size": list(self.input_size)}

    def forward(self, crops):
        idx = (crops.clamp(0, 1) * (self.bins - 1)).round().long()          # (B, 3, h, w)
        onehot = torch.nn.functional.one_hot(idx, self.bins).float()       # (B, 3, h, w, bins)
        hist = onehot.sum(dim=(2, 3))                                       # (B, 3, bins)
        return (hist / hist.sum(dim=2, keepdim=True)).flatten(1)
'''
    )
    conf = tmp_path / "myconf" / "feature"
    conf.mkdir(parents=True)
    (conf / "colorhist.yaml").write_text(
        "_target_: mypkg.colorhist.ColorHistogram\nbins: 6\nsize: [24, 24]\n"
    )
    out = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}",
           "LCDICD_ZOO_CACHE": str(tmp_path / "cache")}  # fmt: skip
    r = subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "eval", f"hydra.searchpath=[file://{tmp_path / 'myconf'}]",
         "feature=colorhist", "data=synthetic_tiny", "methods=[lcdicd,random]", "eval.db_size=all",
         "eval.progress=false", f"hydra.run.dir={out}"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["config"]["feature"]["_target_"] == "mypkg.colorhist.ColorHistogram"
    assert metrics["methods"]["lcdicd"]["lcd"]["n_queries"] == 12
    assert list((tmp_path / "cache" / "features").glob("map-*/features.pt"))


@pytest.mark.parametrize("name", ["dense", "regions", "gt"])
def test_each_proposal_end_to_end_and_the_ragged_map_cache(name: str, tiny_benchmark, tmp_path: Path) -> None:
    """Every proposal runs both settings; a ragged map (regions) is cached with its mask and reloads
    bit for bit; gt reads the query's annotations (its boxes after grid5's six) and is an oracle."""
    proposal = instantiate(OmegaConf.load(CONF / "proposal" / f"{name}.yaml"))
    det = LCDICDDetector(proposal, ThumbnailFeature((8, 8)), HarmonicFusion(), MinPooling(), n_hypotheses=3,
                         progress=False)  # fmt: skip
    det.prepare(tiny_benchmark, RunContext(cache_dir=str(tmp_path)))
    db = det.database
    counts = db.counts
    assert int(counts.min()) >= 6 and db.num_entries == int(counts.sum())
    if name == "dense":
        assert db.valid is None and db.num_parts == 64  # every image of one size: the same 64 boxes
    if name == "gt":
        assert db.valid is None and db.num_parts == 6  # map images have no annotations: grid5
    assert det.reads_ground_truth is (name == "gt")
    qid = sorted(r.id for r in tiny_benchmark.by_role("query"))[0]
    for gt_setting in (False, True):
        p = det.predict(_query(tiny_benchmark, qid, gt=gt_setting))
        rec = tiny_benchmark.image(qid)
        assert p.loc.shape == (rec.height, rec.width) and torch.isfinite(p.loc).all()
        assert 1 <= float(p.loc.min()) and float(p.loc.max()) <= db.num_entries  # harmonic: ranks' range
    if name == "gt":
        image = _query(tiny_benchmark, qid, gt=True).image
        boxes, _ = det.encode(image, tiny_benchmark.annotations_of(qid))
        anns = [[x, y, x + w, y + h] for x, y, w, h in (a.bbox for a in tiny_benchmark.annotations_of(qid))]
        assert len(anns) >= 1 and torch.allclose(boxes[6:].cpu(), torch.tensor(anns, dtype=boxes.dtype))
    again = LCDICDDetector(proposal, ThumbnailFeature((8, 8)), HarmonicFusion(), MinPooling(), n_hypotheses=3,
                           progress=False)  # fmt: skip
    again.prepare(tiny_benchmark, RunContext(cache_dir=str(tmp_path)))
    assert again.map_from_cache and torch.equal(again.database.feats, db.feats)
    assert (again.database.valid is None) == (db.valid is None)
    if db.valid is not None:
        assert torch.equal(again.database.valid, db.valid)
