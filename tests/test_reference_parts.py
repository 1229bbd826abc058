"""Reference-side parts (docs/architecture.md §6.15): part matching, the homography from matched boxes,
warping, the reference part's rank, the per-hypothesis fusion path, and a disappeared object end to end."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from lcdicd_zoo.features.thumbnail import ThumbnailFeature
from lcdicd_zoo.fusion import (
    HarmonicFusion,
    MaxFusion,
    MeanPooling,
    MedianFusion,
    MinPooling,
    RRFFusion,
    ScoreWeightedPooling,
    Top1Pooling,
    fuse_and_pool,
    fuse_and_pool_each,
)
from lcdicd_zoo.models.lcdicd.detector import LCDICDDetector
from lcdicd_zoo.proposals import Grid5Proposals
from lcdicd_zoo.retrieval import FeatureDatabase
from lcdicd_zoo.retrieval.reference_parts import (
    ReferenceParts,
    mutual_matches,
    part_homography,
    reference_part_ranks,
    warp_boxes,
)


def test_mutual_matches_by_hand() -> None:
    """1-D features. Query parts [0 | 1, 5, 9] (part 0 the full image, never matched); reference parts
    [1 | 1.2, 8.5] (padded slot 3 at 5.0, invalid). Query 1 -> ref 1 (0.2) and ref 1's nearest query part
    is 1: a pair. Query 9 -> ref 2 (0.5), ref 2's nearest query is 9: a pair. Query 5 -> ref 1 (3.8 <
    3.5? no: |5 - 1.2| = 3.8, |5 - 8.5| = 3.5 -> ref 2), but ref 2's nearest is query 9: not mutual.
    The padded slot (5.0, a perfect match for query 5) is never used. Expected [-1, 1, -1, 2]."""
    q = torch.tensor([[0.0], [1.0], [5.0], [9.0]])
    ref = torch.tensor([[[1.0], [1.2], [8.5], [5.0]]])
    valid = torch.tensor([[True, True, True, False]])
    assert mutual_matches(q, ref, valid).tolist() == [[-1, 1, -1, 2]]
    # only the full image on the reference side: nothing to match
    assert mutual_matches(q, ref[:, :1], valid[:, :1]).tolist() == [[-1, -1, -1, -1]]


def test_warp_boxes_translation_clip_and_drop() -> None:
    """H = translation by (+5, +3): [0, 0, 10, 10] -> [5, 3, 15, 13]; [88, 0, 94, 4] -> [93, 3, 99, 7]
    clipped to the 96-wide image: [93, 3, 96, 7] (3 px wide, kept); [94, 60, 95, 70] -> [99, 63, 100, 73]
    clipped: [96, 63, 96, 72], width 0: dropped. The identity (None) only clips."""
    h = np.array([[1.0, 0, 5], [0, 1.0, 3], [0, 0, 1.0]])
    boxes = torch.tensor([[0.0, 0, 10, 10], [88, 0, 94, 4], [94, 60, 95, 70]])
    warped, keep = warp_boxes(boxes, h, 96, 72, 1.0)
    assert warped.tolist() == [[5, 3, 15, 13], [93, 3, 96, 7], [96, 63, 96, 72]]
    assert keep.tolist() == [True, True, False]
    same, keep = warp_boxes(boxes, None, 96, 72, 1.0)
    assert torch.equal(same, boxes) and keep.tolist() == [True, True, True]
    # a scaling by 2 maps the box's corners to [2 x0, 2 y0, 2 x1, 2 y1]
    warped, _ = warp_boxes(boxes[:1], np.diag([2.0, 2.0, 1.0]), 96, 72, 1.0)
    assert warped.tolist() == [[0, 0, 20, 20]]


def test_part_homography_recovers_a_shift_and_needs_enough_matches() -> None:
    """Four reference boxes seen 4 px right and 2 px down in the query, matched 1:1 (16 exact corner
    pairs): RANSAC returns the translation [[1, 0, 4], [0, 1, 2]]. With min_matches=5 it returns None;
    a match set that maps the image to a tenth of its area is implausible: None."""
    ref = torch.tensor(
        [[0.0, 0, 64, 48], [5, 5, 20, 15], [30, 8, 50, 30], [10, 25, 25, 40], [40, 30, 60, 45]]
    )
    query = ref + torch.tensor([4.0, 2, 4, 2])
    query[0] = torch.tensor([0.0, 0, 64, 48])
    match = torch.tensor([-1, 1, 2, 3, 4])
    h, why = part_homography(query, ref, match, 64, 48, ReferenceParts())
    assert (
        why == "parts"
        and h is not None
        and np.allclose(h / h[2, 2], [[1, 0, 4], [0, 1, 2], [0, 0, 1]], atol=1e-6)
    )
    assert part_homography(query, ref, match, 64, 48, ReferenceParts(min_matches=5)) == (None, "few_matches")
    small = ref / torch.tensor([np.sqrt(10.0)] * 4)
    assert part_homography(small.float(), ref, match, 64, 48, ReferenceParts()) == (None, "implausible")


def test_reference_part_ranks_by_hand_and_naive() -> None:
    """1-D database, image 0 = [0, 2], image 1 = [3, (pad)]: entries 0, 2, 3. A crop at 2.6 paired with
    entry (0, 1) = 2: distance 0.6; entries strictly closer: 3 (0.4) -> rank 2. A crop at 0.2 paired
    with (1, 0) = 3: distance 2.8; closer: 0 (0.2), 2 (1.8) -> rank 3. Then random features against a
    naive loop over the real entries."""
    db = FeatureDatabase(torch.tensor([10, 11]), torch.tensor([[[0.0], [2.0]], [[3.0], [0.0]]]),
                         torch.tensor([[True, True], [True, False]]))  # fmt: skip
    crops = torch.tensor([[2.6], [0.2]])
    assert reference_part_ranks(crops, db, torch.tensor([0, 1]), torch.tensor([1, 0])).tolist() == [2, 3]
    g = torch.Generator().manual_seed(3)
    feats = torch.randn(5, 4, 8, generator=g)
    valid = torch.arange(4)[None, :] < torch.tensor([4, 2, 3, 4, 1])[:, None]
    db = FeatureDatabase(torch.arange(5), feats, valid)
    crops = torch.randn(6, 8, generator=g)
    rows, slots = torch.tensor([0, 1, 2, 3, 4, 0]), torch.tensor([3, 1, 2, 0, 0, 0])
    got = reference_part_ranks(crops, db, rows, slots)
    for p in range(6):
        entries = feats[valid]
        d = torch.cdist(crops[p : p + 1], entries, compute_mode="donot_use_mm_for_euclid_dist")[0]
        target = torch.cdist(crops[p : p + 1], feats[rows[p], slots[p]][None],
                             compute_mode="donot_use_mm_for_euclid_dist")[0, 0]  # fmt: skip
        assert int(got[p]) == 1 + int((d < target).sum())


@pytest.mark.parametrize("fusion", [HarmonicFusion(), MaxFusion(), MedianFusion(), RRFFusion()])
@pytest.mark.parametrize("pooling", [MinPooling(), MeanPooling(), ScoreWeightedPooling(), Top1Pooling()])
def test_per_hypothesis_path_equals_the_shared_grid_with_the_same_boxes(fusion, pooling) -> None:
    """Every hypothesis given the query's boxes: the per-hypothesis path is bit-identical to the shared
    box grid's (what the paper's configuration runs)."""
    g = torch.Generator().manual_seed(1)
    boxes = Grid5Proposals()(32, 24)
    ranks = torch.randint(1, 50, (3, 6), generator=g)
    scores = torch.rand(3, generator=g)
    shared = fuse_and_pool(fusion, pooling, boxes, ranks, 24, 32, worst_rank=60, scores=scores)
    each = fuse_and_pool_each(fusion, pooling, [boxes] * 3, list(ranks), 24, 32, worst_rank=60, scores=scores)
    assert torch.equal(shared, each)


def test_per_hypothesis_boxes_by_hand() -> None:
    """1 x 4 image, max fusion, min pooling. Hypothesis 0: the full image (rank 2) and its own box
    [2, 0, 4, 1] (rank 9) -> [2, 2, 9, 9]; hypothesis 1: the full image alone (rank 5) -> [5, 5, 5, 5].
    Min pooling -> [2, 2, 5, 5]."""
    full = torch.tensor([[0.0, 0, 4, 1]])
    boxes = [torch.tensor([[0.0, 0, 4, 1], [2, 0, 4, 1]]), full]
    loc = fuse_and_pool_each(MaxFusion(), MinPooling(), boxes, [torch.tensor([2, 9]), torch.tensor([5])],
                             1, 4, worst_rank=10, scores=None)  # fmt: skip
    assert loc.tolist() == [[2.0, 2.0, 5.0, 5.0]]


def test_a_disappeared_object_ranks_badly_at_its_reference_box() -> None:
    """The GT reference (map image 0) shows a bright square at [4, 4, 12, 12]; the query is the same
    picture without it. The query's grid5 boxes hold no box on it; the reference's own box there,
    cropped from the query, shows background, so its rank (the naive count) is bad and max fusion puts
    it on the square's pixels; every pixel is the naive max over the query's and the reference's boxes."""
    g = torch.Generator().manual_seed(0)
    background = torch.full((3, 24, 32), 0.3) + 0.05 * torch.rand(3, 24, 32, generator=g)
    reference = background.clone()
    reference[:, 4:12, 4:12] = 1.0
    query = background
    others = [torch.rand(3, 24, 32, generator=g) for _ in range(4)]
    feature = ThumbnailFeature((4, 4), zero_mean=False, normalize=False)  # raw pixels: 0.3 is far from 1
    grid = Grid5Proposals()(32, 24)
    obj = torch.tensor([[4.0, 4, 12, 12]])
    map_boxes = {0: torch.cat([grid, obj])} | {i: grid for i in range(1, 5)}
    parts = [
        feature(torch.stack([_crop(im, b) for b in map_boxes[i]]))
        for i, im in enumerate([reference, *others])
    ]
    db = FeatureDatabase.from_parts(list(range(5)), parts)

    def detector(rp: ReferenceParts | None) -> LCDICDDetector:
        det = LCDICDDetector(
            Grid5Proposals(), feature, MaxFusion(), MinPooling(), progress=False, reference_parts=rp
        )
        det.index.build(db)
        det.map_boxes = map_boxes
        return det

    plain = detector(None).locate(query, hypothesis_ids=[0])
    det = detector(ReferenceParts(alignment="identity"))
    with_ref = det.locate(query, hypothesis_ids=[0])
    entries = db.feats[db.mask]
    ref_boxes = map_boxes[0][1:]  # every reference part but the full image, at its own place (identity)
    crops = feature(torch.stack([_crop(query, box) for box in ref_boxes]))
    d = torch.cdist(crops, entries, compute_mode="donot_use_mm_for_euclid_dist")
    target = torch.cdist(crops, parts[0][1:], compute_mode="donot_use_mm_for_euclid_dist").diagonal()
    ranks = 1 + (d < target[:, None]).sum(dim=1)
    assert int(ranks[-1]) > 20  # the square's own box, of 31 entries: background matches it badly
    expected = plain.loc.clone()
    for v in range(24):  # naive max fusion: the pixel-centre rule, box by box
        for u in range(32):
            for (x0, y0, x1, y1), r in zip(ref_boxes.tolist(), ranks.tolist(), strict=True):
                if x0 <= u + 0.5 < x1 and y0 <= v + 0.5 < y1:
                    expected[v, u] = max(float(expected[v, u]), float(r))
    assert torch.equal(with_ref.loc, expected)
    assert float(with_ref.loc[4:12, 4:12].min()) >= float(ranks[-1]) > float(plain.loc[4:12, 4:12].max())
    assert set(with_ref.timings) == {"features", "lcd", "reference", "icd"}
    assert det.diagnostics() == {}  # identity alignment: no homography to count


def _crop(image: torch.Tensor, box: torch.Tensor) -> torch.Tensor:
    """The crop ThumbnailFeature sees, cut as the detector cuts it (one roi_align)."""
    from lcdicd_zoo.proposals import crop_boxes

    return crop_boxes(image[None], box.reshape(1, 4), (4, 4))[0]


def test_map_boxes_cached_as_encoded_and_a_damaged_file_is_one_error(tiny_benchmark, tmp_path) -> None:
    """The cached boxes are those the map index cut (proposal_boxes on each decoded map image), a second
    prepare reads them back, the detector checks their counts against the map features, and a file that
    does not load is one UserError naming it (exit 2)."""
    from lcdicd_zoo.context import RunContext
    from lcdicd_zoo.data.tensors import to_tensor
    from lcdicd_zoo.errors import UserError
    from lcdicd_zoo.proposals import proposal_boxes
    from lcdicd_zoo.retrieval.reference_parts import BOXES, map_boxes

    det = LCDICDDetector(Grid5Proposals(), ThumbnailFeature((4, 4)), MaxFusion(), MinPooling(),
                         progress=False, reference_parts=ReferenceParts())  # fmt: skip
    det.prepare(tiny_benchmark, RunContext(cache_dir=str(tmp_path)))
    first = min(det.map_boxes)
    image = to_tensor(tiny_benchmark.load_image(first))
    assert torch.equal(det.map_boxes[first], proposal_boxes(Grid5Proposals(), image).float())
    again = map_boxes(tiny_benchmark, Grid5Proposals(), cache_dir=str(tmp_path))
    assert sorted(again) == sorted(det.map_boxes)
    assert all(torch.equal(again[i], det.map_boxes[i]) for i in again)
    query = tiny_benchmark.by_role("query")[0]
    pred = det.locate(
        to_tensor(tiny_benchmark.load_image(query.id)), hypothesis_ids=[tiny_benchmark.reference_of(query.id)]
    )
    counts = det.alignment_counts
    assert pred.loc.shape == (query.height, query.width) and counts["parts"] + counts["identity"] == 1
    assert counts["identity"] == counts["few_matches"] + counts["ransac"] + counts["implausible"]
    (entry,) = (tmp_path / "features").glob("map-boxes-*")
    (entry / BOXES).write_bytes(b"not a tensor file")
    with pytest.raises(UserError, match=BOXES):
        map_boxes(tiny_benchmark, Grid5Proposals(), cache_dir=str(tmp_path), on_mismatch="refuse")


def test_a_bad_reference_parts_key_is_one_line_exit_2(tmp_path, monkeypatch) -> None:
    """The schema checks the group before any work: an unknown alignment names its key."""
    from helpers import run_cli

    code, text = run_cli(
        ["eval", "data=synthetic_tiny", "+reference_parts=parts", "reference_parts.alignment=sideways"],
        tmp_path,
        monkeypatch,
        tmp_path / "cache",
    )
    assert code == 2 and "reference_parts.alignment" in text, text
    assert len(text.strip().splitlines()) == 1, text
