"""The batched differencing kernels against the per-pair ones (the reference), and the reference-based
detectors' caches: references and keypoints found once change no map (docs/architecture.md §6.8–6.10)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.detector import Query
from lcdicd_zoo.features.thumbnail import ThumbnailFeature
from lcdicd_zoo.fusion.pooling import MinPooling
from lcdicd_zoo.models.differencing import batched as bat
from lcdicd_zoo.models.differencing.detector import PixelDiffDetector, SSIMDiffDetector
from lcdicd_zoo.models.differencing.filters import masked_blur, normalize_colours
from lcdicd_zoo.models.differencing.pca_kmeans import pca_kmeans_score
from lcdicd_zoo.models.differencing.pixel import cva_score, otsu_threshold, pixel_difference
from lcdicd_zoo.models.differencing.ssim import ssim_change
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.registration.homography import HomographyRegistration, to_uint8, warp_to_query
from lcdicd_zoo.retrieval.reference import ReferenceRetrieval, load_reference


def _inputs(b: int = 4, h: int = 23, w: int = 31) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """A query, ``b`` references and their masks: random, one mask empty, one full, one reference
    constant (its std is 0)."""
    gen = torch.Generator().manual_seed(0)
    q = torch.rand(3, h, w, generator=gen)
    refs = torch.rand(b, 3, h, w, generator=gen)
    refs[2] = 0.25
    masks = torch.rand(b, h, w, generator=gen) > 0.3
    masks[1] = False
    masks[3] = True
    return q, refs, masks


@pytest.mark.parametrize("masked", [False, True])
def test_batched_kernels_equal_the_per_pair_ones(masked: bool) -> None:
    """Blur, colour standardisation, pixel_diff, CVA and SSIM of each reference, batched, are the
    per-pair functions' maps within float32 rounding (one Gaussian by convolution, the other by
    banded matrices)."""
    q, refs, masks = _inputs()
    m = masks if masked else None
    per = [None if m is None else m[i] for i in range(len(refs))]
    want = torch.stack([masked_blur(r, mi, 1.3) for r, mi in zip(refs, per, strict=True)])
    torch.testing.assert_close(bat.blur(refs, m, 1.3), want, atol=1e-5, rtol=1e-5)
    want = torch.stack([normalize_colours(r, mi) for r, mi in zip(refs, per, strict=True)])
    torch.testing.assert_close(bat.normalize_colours(refs, m), want, atol=1e-5, rtol=1e-5)
    cases = [
        (
            bat.pixel_difference(q, refs, m, 1.0),
            [pixel_difference(q, r, mi, 1.0) for r, mi in zip(refs, per, strict=True)],
        ),
        (bat.cva_score(q, refs, m), [cva_score(q, r, mi) for r, mi in zip(refs, per, strict=True)]),
        (bat.ssim_change(q, refs, m), [ssim_change(q, r, mi) for r, mi in zip(refs, per, strict=True)]),
    ]
    for got, maps in cases:
        torch.testing.assert_close(got, torch.stack(maps), atol=2e-5, rtol=1e-5)


def test_batched_pca_kmeans_equals_the_per_image_one() -> None:
    """Celik's PCA-k-means per difference image, batched (float64 as the per-image path): the same
    soft scores on a blob image with a random mask, an empty mask (0.5 everywhere), a full one and a
    mask leaving a third uncovered, and without a mask; images stop iterating at different rounds."""
    gen = torch.Generator().manual_seed(0)
    d = torch.rand(4, 23, 31, generator=gen)
    d[:, 7:11, 8:15] += 1.0
    mask = torch.rand(4, 23, 31, generator=gen) > 0.1
    mask[1], mask[2] = False, True
    mask[3, :, :10] = False
    for m in (mask, None):
        want = torch.stack([pca_kmeans_score(d[i], None if m is None else m[i]) for i in range(4)])
        torch.testing.assert_close(bat.pca_kmeans_score(d, m), want, atol=1e-6, rtol=1e-6)
    assert torch.all(bat.pca_kmeans_score(d, mask)[1] == 0.5)


def test_batched_otsu_equals_the_per_image_threshold() -> None:
    """Float64 throughout, the same bins: each row's threshold is the per-image one exactly, with the
    hand cases: no covered value gives 0, a constant row its value (here 0.75)."""
    gen = torch.Generator().manual_seed(1)
    values = torch.rand(4, 200, generator=gen, dtype=torch.float64)
    values[2] = 0.75
    mask = torch.rand(4, 200, generator=gen) > 0.5
    mask[3] = False
    got = bat.otsu_thresholds(values, mask)
    want = [otsu_threshold(values[i][mask[i]]) for i in range(3)]
    assert got[:3].tolist() == [float(t) for t in want]
    assert got[2].item() == 0.75 and got[3].item() == 0.0


def _query(bench, qid: int) -> Query:
    rec = bench.image(qid)
    img = torch.from_numpy(bench.load_image(rec)).permute(2, 0, 1).float() / 255
    db = torch.tensor(sorted(r.id for r in bench.by_role("map")))
    return Query(rec, img, db, None)


def _retrieval() -> ReferenceRetrieval:
    return ReferenceRetrieval(
        Grid5Proposals(), ThumbnailFeature((8, 8)), n_hypotheses=3, top=3, progress=False
    )


def test_cached_references_and_keypoints_change_no_map(tiny_benchmark, tmp_path: Path) -> None:
    """aligned_diff with its caches (each map image decoded once, the query's keypoints once per
    query, a map image's once per run) gives bit for bit the map of the naive path: per pair, load
    the reference, register the two uint8 images from scratch, warp, pixel_diff, fill, then min;
    across queries that share references, so that cache hits are exercised."""
    reg = HomographyRegistration()
    det = PixelDiffDetector(_retrieval(), MinPooling(), sigma=1.0, registration=reg)
    det.prepare(tiny_benchmark, RunContext(cache_dir=str(tmp_path)))
    for qid in sorted(r.id for r in tiny_benchmark.by_role("query"))[:4]:
        query = _query(tiny_benchmark, qid)
        got = det.predict(query)
        maps = []
        for ref_id in got.hypothesis_ids.tolist():
            ref = load_reference(tiny_benchmark, ref_id, tuple(query.image.shape[-2:]))
            found = reg(to_uint8(query.image), to_uint8(ref))
            covered = None
            if found.homography is not None:
                ref, covered = warp_to_query(ref, found.homography, tuple(query.image.shape[-2:]))
            loc = pixel_difference(query.image, ref, covered, 1.0)
            maps.append(loc if covered is None else torch.where(covered, loc, torch.zeros_like(loc)))
        assert torch.equal(got.loc, torch.stack(maps).amin(dim=0))
    assert len(det._refs) <= 4 * 3 and all(entry[1] is not None for entry in det._refs.values())


@pytest.mark.parametrize(("cls", "atol"), [(PixelDiffDetector, 5e-5), (SSIMDiffDetector, 5e-4)])
def test_batched_detector_equals_the_per_pair_detector(
    cls, atol: float, tiny_benchmark, tmp_path: Path
) -> None:
    """``batched=true`` pools the same maps as the per-pair path, within float32 rounding, registered
    references (and their uncovered pixels) included (SSIM's variances ``E[x²] − E[x]²`` cancel, so its
    rounding is ten times larger: 1.5e-4 seen on a map in [0, 2]). Not CVA: a magnitude that rounding
    moves across one of Otsu's bin edges can move the threshold far where the between-class variance
    is flat; nor PCA-k-means, whose 2-means a 1-ulp change of the magnitude can send to other clusters
    (both seen on the tiny world): their batched kernels are compared on equal inputs above, where
    PCA-k-means agrees exactly."""
    ctx = RunContext(cache_dir=str(tmp_path))
    reg = HomographyRegistration()
    per_pair = cls(_retrieval(), MinPooling(), registration=reg)
    batched = cls(_retrieval(), MinPooling(), registration=reg, batched=True)
    per_pair.prepare(tiny_benchmark, ctx)
    batched.prepare(tiny_benchmark, ctx)
    for qid in sorted(r.id for r in tiny_benchmark.by_role("query"))[:3]:
        a, b = per_pair.predict(_query(tiny_benchmark, qid)), batched.predict(_query(tiny_benchmark, qid))
        assert torch.equal(a.hypothesis_ids, b.hypothesis_ids)
        torch.testing.assert_close(b.loc, a.loc, atol=atol, rtol=1e-5)
    assert batched.diagnostics() == per_pair.diagnostics()
