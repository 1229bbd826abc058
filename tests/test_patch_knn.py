"""PatchCore-style patch_knn (architecture §6.12): coreset, patch aggregation, nearest-bank distance,
the detector's map and reference banks, an empty bank."""

from __future__ import annotations

import logging
from pathlib import Path

import torch
import torch.nn.functional as F

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import load_benchmark
from lcdicd_zoo.detector import Query
from lcdicd_zoo.features.base import FeatureExtractor
from lcdicd_zoo.features.thumbnail import ThumbnailFeature
from lcdicd_zoo.models.patch_knn.detector import PatchKNNDetector
from lcdicd_zoo.models.patch_knn.torch_model import greedy_coreset, nearest_distance, patch_features
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.retrieval.reference import ReferenceRetrieval, load_reference


class PixelMap(FeatureExtractor):
    """A training-free dense map for tests: the image itself, average-pooled 2 x 2."""

    input_size, dim = (8, 8), 3

    def fingerprint(self) -> dict:
        return {"name": "pixelmap"}

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        return crops.mean(dim=(2, 3))

    def feature_map(self, images: torch.Tensor) -> torch.Tensor:
        return F.avg_pool2d(images, 2)


def naive_coreset(points: list[list[float]], k: int, start: int) -> list[int]:
    chosen = [start]
    while len(chosen) < k:
        dists = [
            min(sum((a - b) ** 2 for a, b in zip(p, points[c], strict=True)) ** 0.5 for c in chosen)
            for p in points
        ]
        chosen.append(max(range(len(points)), key=lambda i: (dists[i], -i)))
    return chosen


def test_greedy_coreset_by_hand_and_against_the_loop() -> None:
    """On the line {0, 1, 2, 10, 11} from index 0: the farthest is 11 (index 4); then the distances to
    {0, 11} are (0, 1, 2, 1, 0), so index 2. k >= N keeps all, k = 0 none."""
    x = torch.tensor([[0.0], [1.0], [2.0], [10.0], [11.0]])
    assert greedy_coreset(x, 3, None, start=0).tolist() == [0, 4, 2]
    assert greedy_coreset(x, 9).tolist() == [0, 1, 2, 3, 4] and greedy_coreset(x, 0).numel() == 0
    pts = torch.rand(60, 2, generator=torch.Generator().manual_seed(0))
    assert greedy_coreset(pts, 12, None, start=7).tolist() == naive_coreset(pts.tolist(), 12, 7)
    a, b = greedy_coreset(pts, 5, None, seed=3), greedy_coreset(pts, 5, None, seed=3)
    assert torch.equal(a, b)  # seeded start


def test_nearest_distance_and_patch_aggregation_by_hand() -> None:
    """Bank {(0, 0), (3, 4)}: queries (0, 0), (3, 0), (6, 8) are 0, 3 and 5 away; an empty bank gives 0.
    A 3 x 3 map with 9 in the centre: 3 x 3 means over the in-image window are 9/4 at a corner, 9/6 on
    an edge, 1 in the centre."""
    bank = torch.tensor([[0.0, 0.0], [3.0, 4.0]])
    q = torch.tensor([[0.0, 0.0], [3.0, 0.0], [6.0, 8.0]])
    assert nearest_distance(q, bank, chunk=2).tolist() == [0.0, 3.0, 5.0]
    assert nearest_distance(q, torch.empty(0, 2)).tolist() == [0.0, 0.0, 0.0]
    m = torch.zeros(1, 1, 3, 3)
    m[0, 0, 1, 1] = 9.0
    p = patch_features(m, 3)[0, :, 0].reshape(3, 3)
    assert torch.allclose(p, torch.tensor([[2.25, 1.5, 2.25], [1.5, 1.0, 1.5], [2.25, 1.5, 2.25]]))


def _query(bench, qid: int, gt: bool) -> Query:
    rec = bench.image(qid)
    img = torch.from_numpy(bench.load_image(rec)).permute(2, 0, 1).float() / 255
    return Query(
        rec,
        img,
        torch.tensor(sorted(r.id for r in bench.by_role("map"))),
        bench.reference_of(qid) if gt else None,
    )


def test_map_bank_detector(small_benchmark: Path, tmp_path: Path) -> None:
    """3 map images of 40 x 30 -> 20 x 15 patches each = 900 candidates, coreset of 50; the LoC is the
    upsampled nearest-bank distance (no smoothing with sigma = 0); a query equal to a map image has
    distance 0 at every bank patch it contains."""
    bench = load_benchmark(small_benchmark)
    det = PatchKNNDetector(PixelMap(), bank_size=50, neighbourhood=1, sigma=0.0, progress=False)
    det.prepare(bench, RunContext(cache_dir=str(tmp_path)))
    assert det.bank.shape == (50, 3) and not det.retrieves
    q = _query(bench, 20, gt=False)
    pred = det.predict(q)
    assert pred.loc.shape == (30, 40) and pred.hypothesis_ids is None
    patches = F.avg_pool2d(q.image[None], 2).flatten(2)[0].T
    want = nearest_distance(patches, det.bank).reshape(1, 1, 15, 20)
    want = F.interpolate(want, size=(30, 40), mode="bilinear", align_corners=False)[0, 0]
    torch.testing.assert_close(pred.loc, want)


def test_reference_bank_and_empty_bank(small_benchmark: Path, tmp_path: Path, caplog) -> None:
    """source=reference, GT viewpoint: the bank is the GT reference's patches, so a query equal to its
    reference would score 0; here the LoC is the distance to the reference's own patches.
    bank_size=0: an empty bank, LoC 0 everywhere and a warning."""
    bench = load_benchmark(small_benchmark)
    retrieval = ReferenceRetrieval(Grid5Proposals(), ThumbnailFeature((8, 8)), n_hypotheses=2, progress=False)
    det = PatchKNNDetector(PixelMap(), source="reference", retrieval=retrieval, neighbourhood=1, sigma=0.0)
    det.prepare(bench, RunContext(cache_dir=str(tmp_path)))
    q = _query(bench, 20, gt=True)
    pred = det.predict(q)
    assert det.retrieves and pred.hypothesis_ids.tolist() == [10]
    ref_patches = F.avg_pool2d(load_reference(bench, 10, (30, 40))[None], 2).flatten(2)[0].T
    patches = F.avg_pool2d(q.image[None], 2).flatten(2)[0].T
    want = F.interpolate(
        nearest_distance(patches, ref_patches).reshape(1, 1, 15, 20), size=(30, 40), mode="bilinear"
    )
    torch.testing.assert_close(pred.loc, want[0, 0])
    assert len(det.predict(_query(bench, 20, gt=False)).hypothesis_ids) == 2
    empty = PatchKNNDetector(PixelMap(), bank_size=0, progress=False)
    with caplog.at_level(logging.WARNING):
        empty.prepare(bench, RunContext(cache_dir=str(tmp_path)))
    assert "memory bank is empty" in caplog.text
    assert torch.equal(empty.predict(q).loc, torch.zeros(30, 40))
