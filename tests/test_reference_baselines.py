"""The reference-based baselines' shared frame (architecture §6.10): retrieval = LCD-ICD's, the GT rule,
top-Y pooling, other-size references, failed registrations and uncovered pixels, degenerate images."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest
import torch
from helpers import compose
from hydra.utils import instantiate

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import load_benchmark
from lcdicd_zoo.detector import Query
from lcdicd_zoo.features.thumbnail import ThumbnailFeature
from lcdicd_zoo.fusion.pooling import MinPooling
from lcdicd_zoo.fusion.rank_fusion import HarmonicFusion
from lcdicd_zoo.models.differencing.detector import (
    CVADetector,
    PCAKMeansDetector,
    PixelDiffDetector,
    SSIMDiffDetector,
)
from lcdicd_zoo.models.differencing.pixel import pixel_difference
from lcdicd_zoo.models.lcdicd.detector import LCDICDDetector
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.registration.homography import HomographyRegistration, Registration
from lcdicd_zoo.retrieval.reference import ReferenceRetrieval, load_reference


def _query(bench, qid: int, gt: bool) -> Query:
    rec = bench.image(qid)
    img = torch.from_numpy(bench.load_image(rec)).permute(2, 0, 1).float() / 255
    db = torch.tensor(sorted(r.id for r in bench.by_role("map")))
    return Query(rec, img, db, bench.reference_of(qid) if gt else None)


def _retrieval(top: int = 1, n: int = 4) -> ReferenceRetrieval:
    return ReferenceRetrieval(
        Grid5Proposals(), ThumbnailFeature((8, 8)), n_hypotheses=n, top=top, progress=False
    )


def test_lcd_retrieval_gives_lcdicds_hypotheses(tiny_benchmark, tmp_path: Path) -> None:
    """Same proposals, feature and NBNN weights: the same hypotheses and scores as method lcdicd, and
    the same cached map features (one cache file)."""
    ctx = RunContext(cache_dir=str(tmp_path))
    lcd = LCDICDDetector(
        Grid5Proposals(), ThumbnailFeature((8, 8)), HarmonicFusion(), MinPooling(), 4, progress=False
    )
    lcd.prepare(tiny_benchmark, ctx)
    retrieval = _retrieval()
    retrieval.prepare(tiny_benchmark, ctx)
    assert len(list((tmp_path / "features").glob("map-*/features.pt"))) == 1
    for qid in sorted(r.id for r in tiny_benchmark.by_role("query"))[:4]:
        ids, scores = retrieval.find(_query(tiny_benchmark, qid, gt=False))
        want = lcd.predict(_query(tiny_benchmark, qid, gt=False))
        assert torch.equal(ids, want.hypothesis_ids) and torch.equal(scores, want.hypothesis_scores)
        gt_ids, gt_scores = retrieval.find(_query(tiny_benchmark, qid, gt=True))
        assert gt_ids.tolist() == [tiny_benchmark.reference_of(qid)] and gt_scores is None


def test_both_retrieval_configs_compose() -> None:
    for name, parts in (("lcd", 6), ("global", 1)):
        r = instantiate(compose("eval", [f"retrieval={name}", "feature=thumbnail"]).retrieval)
        assert isinstance(r, ReferenceRetrieval) and r.proposal(40, 30).shape == (parts, 4) and r.top == 10


def test_pixel_diff_is_the_difference_to_its_references(tiny_benchmark, tmp_path: Path) -> None:
    """GT viewpoint: the GT reference alone. Simultaneous, top = 2 with min pooling: the pixel-wise
    minimum of the maps against the two best hypotheses; all Y hypotheses are returned."""
    det = PixelDiffDetector(_retrieval(top=2), MinPooling(), sigma=1.0)
    det.prepare(tiny_benchmark, RunContext(cache_dir=str(tmp_path)))
    qid = sorted(r.id for r in tiny_benchmark.by_role("query"))[0]
    rec = tiny_benchmark.image(qid)
    q = _query(tiny_benchmark, qid, gt=True)
    ref = load_reference(tiny_benchmark, tiny_benchmark.reference_of(qid), (rec.height, rec.width))
    got = det.predict(q)
    assert got.hypothesis_ids.tolist() == [tiny_benchmark.reference_of(qid)]
    torch.testing.assert_close(got.loc, pixel_difference(q.image, ref, sigma=1.0))
    sim = det.predict(_query(tiny_benchmark, qid, gt=False))
    assert len(sim.hypothesis_ids) == 4
    maps = [pixel_difference(q.image, load_reference(tiny_benchmark, i, (rec.height, rec.width)), sigma=1.0)
            for i in sim.hypothesis_ids[:2].tolist()]  # fmt: skip
    torch.testing.assert_close(sim.loc, torch.minimum(*maps))
    assert set(sim.timings) == {"retrieval", "load_reference", "compare"} and det.diagnostics() == {}


def test_a_reference_of_another_size_is_resized(small_benchmark: Path) -> None:
    bench = load_benchmark(small_benchmark)
    assert load_reference(bench, 10, (15, 20)).shape == (3, 15, 20)
    assert load_reference(bench, 10, (60, 80)).shape == (3, 60, 80)
    assert torch.equal(
        load_reference(bench, 10, (30, 40)), torch.from_numpy(bench.load_image(10)).permute(2, 0, 1) / 255
    )


class FixedRegistration(HomographyRegistration):
    """Always the given answer (a shift, or a failure)."""

    def __init__(self, answer: Registration) -> None:
        super().__init__()
        object.__setattr__(self, "answer", answer)

    def __call__(self, query_rgb: np.ndarray, reference_rgb: np.ndarray, *keypoints: object) -> Registration:
        return self.answer


def test_failed_registration_falls_back_unaligned_with_a_warning_and_a_count(
    small_benchmark: Path, tmp_path: Path, caplog
) -> None:
    """Random-noise images of 40 x 30 have nothing to register: the map is the unaligned pixel_diff,
    each failure is logged (up to the limit) and counted."""
    bench = load_benchmark(small_benchmark)
    det = PixelDiffDetector(_retrieval(n=3), MinPooling(), sigma=1.0, registration=HomographyRegistration())
    det.prepare(bench, RunContext(cache_dir=str(tmp_path)))
    with caplog.at_level(logging.WARNING):
        got = det.predict(_query(bench, 20, gt=True))
    assert "registration failed" in caplog.text and "unaligned fallback" in caplog.text
    assert det.diagnostics() == {"registration": {"features": 0, "ecc": 0, "failed": 1}}
    ref = load_reference(bench, 10, (30, 40))
    torch.testing.assert_close(got.loc, pixel_difference(_query(bench, 20, True).image, ref, sigma=1.0))
    assert set(got.timings) >= {"register"}


def test_uncovered_pixels_get_the_defined_loc(small_benchmark: Path, tmp_path: Path) -> None:
    """A registration shifting the reference 4 px right leaves the query's first 4 columns uncovered:
    they get exactly uncovered_loc (here -1, to see it); the rest is finite."""
    bench = load_benchmark(small_benchmark)
    shift = Registration(np.array([[1, 0, 4], [0, 1, 0], [0, 0, 1.0]]), "features", 30, "")
    for cls in (PixelDiffDetector, SSIMDiffDetector, CVADetector, PCAKMeansDetector):
        det = cls(_retrieval(n=3), MinPooling(), registration=FixedRegistration(shift), uncovered_loc=-1.0)
        det.prepare(bench, RunContext(cache_dir=str(tmp_path)))
        loc = det.predict(_query(bench, 20, gt=True)).loc
        assert torch.all(loc[:, :4] == -1.0) and torch.isfinite(loc).all() and bool((loc[:, 4:] > -1).all())
        assert det.diagnostics()["registration"]["features"] == 1


@pytest.mark.parametrize(
    ("cls", "value"),
    [(PixelDiffDetector, 0.0), (SSIMDiffDetector, 0.0), (CVADetector, 0.0), (PCAKMeansDetector, 0.5)],
)
def test_constant_images_give_defined_maps(cls, value: float, tmp_path: Path) -> None:
    """A constant query against a constant reference of another colour: standardised, both are 0, so
    pixel_diff and CVA give 0; SSIM of two constants a, b is (2ab + C1) / (a² + b² + C1), here for
    0.5 vs 0.5 exactly 1, so LoC 0; PCA-k-means has one cluster: 0.5. Never NaN."""
    det = cls(_retrieval(n=1), MinPooling())
    q, r = torch.full((3, 12, 16), 0.5), torch.full((3, 12, 16), 0.8)
    loc = det.pair_loc(q, r if cls is not SSIMDiffDetector else q.clone(), None)
    assert torch.isfinite(loc).all() and torch.allclose(loc.float(), torch.full((12, 16), value), atol=1e-6)
