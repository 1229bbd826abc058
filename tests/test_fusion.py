"""Box-space rank fusion and hypothesis pooling: hand-worked pixels, a naive per-pixel reference, and an
end-to-end check with coordinate-faithful features (proposals -> crops -> ranks -> LoC)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from hydra.utils import instantiate
from omegaconf import OmegaConf

from lcdicd_zoo.fusion import (
    ArithmeticFusion,
    HarmonicFusion,
    MeanPooling,
    MinPooling,
    arithmetic_fusion,
    harmonic_fusion,
)
from lcdicd_zoo.proposals import Grid5Proposals, crop_boxes
from lcdicd_zoo.retrieval import FeatureDatabase, lcd_icd_scores_for

CONF = Path(__file__).resolve().parents[1] / "conf"

# H = 2, W = 5: box A = [0, 3) x [0, 2) covers columns 0-2, box B = [1, 4) x [0, 2) columns 1-3, column 4
# is covered by neither (worst rank 12).
TWO_BOXES = torch.tensor([[0.0, 0.0, 3.0, 2.0], [1.0, 0.0, 4.0, 2.0]])


def test_harmonic_two_overlapping_boxes() -> None:
    """Ranks A = 1, B = 3: column 0 (A only) 1/(1/1) = 1; columns 1-2 (both) 2 / (1 + 1/3) = 1.5;
    column 3 (B only) 3; column 4 (none) the worst rank 12. Both rows alike."""
    loc = harmonic_fusion(TWO_BOXES, torch.tensor([[1, 3]]), 2, 5, worst_rank=12)
    assert loc.shape == (1, 2, 5) and loc.dtype == torch.get_default_dtype()
    assert torch.allclose(loc[0], torch.tensor([1.0, 1.5, 1.5, 3.0, 12.0]).expand(2, 5))


def test_arithmetic_two_overlapping_boxes() -> None:
    """Ranks A = 1, B = 3: columns [1, (1 + 3) / 2 = 2, 2, 3, 12 (uncovered)]."""
    loc = arithmetic_fusion(TWO_BOXES, torch.tensor([[1, 3]]), 2, 5, worst_rank=12)
    assert torch.allclose(loc[0], torch.tensor([1.0, 2.0, 2.0, 3.0, 12.0]).expand(2, 5))


def test_three_nested_boxes_harmonic() -> None:
    """Full 4x4 image rank 4, left half rank 2, top-left pixel rank 1: pixel (0, 0) has all three ->
    3 / (1/4 + 1/2 + 1) = 3 / 1.75 = 12/7; the rest of the left half 2 / (1/4 + 1/2) = 8/3; right half 4."""
    boxes = torch.tensor([[0.0, 0.0, 4.0, 4.0], [0.0, 0.0, 2.0, 4.0], [0.0, 0.0, 1.0, 1.0]])
    loc = HarmonicFusion()(boxes, torch.tensor([[4, 2, 1]]), 4, 4, worst_rank=99)[0]
    expected = torch.full((4, 4), 4.0)
    expected[:, :2] = 8 / 3
    expected[0, 0] = 12 / 7
    assert torch.allclose(loc, expected)


def test_hypotheses_at_once_and_pooling() -> None:
    """Hypothesis 0 ranks [1, 3] (as above), hypothesis 1 ranks [2, 2] -> 2 wherever covered.
    Harmonic:   h0 [1, 1.5, 1.5, 3, 12], h1 [2, 2, 2, 2, 12]
                min  [1, 1.5, 1.5, 2, 12], mean [1.5, 1.75, 1.75, 2.5, 12].
    Arithmetic: h0 [1, 2, 2, 3, 12], h1 [2, 2, 2, 2, 12]
                min  [1, 2, 2, 2, 12], mean [1.5, 2, 2, 2.5, 12]."""
    ranks = torch.tensor([[1, 3], [2, 2]])
    harm = HarmonicFusion()(TWO_BOXES, ranks, 2, 5, worst_rank=12)
    assert harm.shape == (2, 2, 5)
    assert torch.allclose(harm[1], torch.tensor([2.0, 2, 2, 2, 12]).expand(2, 5))
    assert torch.allclose(MinPooling()(harm), torch.tensor([1.0, 1.5, 1.5, 2, 12]).expand(2, 5))
    assert torch.allclose(MeanPooling()(harm), torch.tensor([1.5, 1.75, 1.75, 2.5, 12]).expand(2, 5))
    arith = ArithmeticFusion()(TWO_BOXES, ranks, 2, 5, worst_rank=12)
    assert torch.allclose(MinPooling()(arith), torch.tensor([1.0, 2, 2, 2, 12]).expand(2, 5))
    assert torch.allclose(MeanPooling()(arith), torch.tensor([1.5, 2, 2, 2.5, 12]).expand(2, 5))
    with pytest.raises(ValueError):
        MinPooling()(harm[0])


def test_pixel_membership_follows_the_centre_rule() -> None:
    """Box [0.6, 0, 2.4, 1] holds only the centre 1.5 (0.5 < 0.6, 2.5 >= 2.4): column 1 alone gets rank 2,
    the full-image box gives rank 4 elsewhere -> [4, 2 / (1/4 + 1/2) = 8/3, 4]."""
    boxes = torch.tensor([[0.0, 0.0, 3.0, 1.0], [0.6, 0.0, 2.4, 1.0]])
    loc = harmonic_fusion(boxes, torch.tensor([[4, 2]]), 1, 3, worst_rank=10)
    assert torch.allclose(loc[0, 0], torch.tensor([4.0, 8 / 3, 4.0]))


def naive_fusion(boxes: torch.Tensor, ranks: torch.Tensor, h: int, w: int, worst: float, rule: str):
    """Reference: loop over hypotheses, pixels and boxes; pixel (u, v) is in box [x0, x1) x [y0, y1) iff
    its centre (u + .5, v + .5) is (random boxes below always hold at least one centre)."""
    out = torch.empty(ranks.shape[0], h, w, dtype=torch.float64)
    for y in range(ranks.shape[0]):
        for v in range(h):
            for u in range(w):
                covering = [
                    float(ranks[y, j])
                    for j, (x0, y0, x1, y1) in enumerate(boxes.tolist())
                    if x0 <= u + 0.5 < x1 and y0 <= v + 0.5 < y1
                ]
                if not covering:
                    out[y, v, u] = worst
                elif rule == "harmonic":
                    out[y, v, u] = len(covering) / sum(1 / r for r in covering)
                else:
                    out[y, v, u] = sum(covering) / len(covering)
    return out


@pytest.mark.parametrize("rule", ["harmonic", "arithmetic"])
def test_fusion_matches_naive_reference_on_random_boxes(rule: str) -> None:
    g = torch.Generator().manual_seed(3)
    h, w, y = 13, 17, 3
    fuse = {"harmonic": HarmonicFusion, "arithmetic": ArithmeticFusion}[rule]()
    for trial in range(12):
        n = int(torch.randint(1, 7, (1,), generator=g))
        size = torch.tensor([w, h], dtype=torch.float64)
        lo = torch.rand(n, 2, generator=g, dtype=torch.float64) * (size + 3) - 3  # may start outside
        lo = torch.minimum(lo, size - 1)
        # at least 1 px inside the image on each axis, so every box holds a pixel centre
        hi = lo.clamp(min=0) + 1 + torch.rand(n, 2, generator=g, dtype=torch.float64) * size
        boxes = torch.cat([lo, hi], dim=1)
        if trial % 2 == 0:  # with the full-image box no pixel is uncovered
            boxes = torch.cat([torch.tensor([[0.0, 0.0, w, h]], dtype=torch.float64), boxes])
        ranks = torch.randint(1, 50, (y, boxes.shape[0]), generator=g)
        got = fuse(boxes, ranks, h, w, worst_rank=60)
        expected = naive_fusion(boxes, ranks, h, w, 60.0, rule)
        assert torch.allclose(got.double(), expected, rtol=1e-6, atol=1e-5), (trial, boxes, ranks)


def test_yamls_instantiate_the_rules() -> None:
    for group, name, cls in [
        ("fusion", "harmonic", HarmonicFusion),
        ("fusion", "arithmetic", ArithmeticFusion),
        ("pooling", "min", MinPooling),
        ("pooling", "mean", MeanPooling),
    ]:
        assert isinstance(instantiate(OmegaConf.load(CONF / group / f"{name}.yaml")), cls)


def test_oracle_like_features_put_the_highest_loc_on_the_pasted_patch() -> None:
    """Features = the 8x8 crop of each grid5 box, flattened: identical crops give identical features.

    36x24 images, grid5 thirds at u = 12, 24 and v = 8, 16. The query is its reference with an object
    pasted at u in [2, 10), v in [2, 6): inside the full box (0) and the top-left box (2) only. The map
    holds the reference, 3 images of the same place that show the object (+ small noise) and 4 unrelated
    ones. In the GT-viewpoint setting the 4 unchanged parts match the reference at distance 0 (rank 1);
    the 2 changed parts are closer to the object-showing images, so the reference ranks >= 4 there.
    Harmonic LoC: the top-left cell [0, 12) x [0, 8) is covered by boxes 0 and 2 only: 2 / s with
    s = 1/r0 + 1/r2 <= 1/2. Every other pixel is also covered by at least one rank-1 box, e.g. {0, 2, 3}:
    3 / (s + 1) < 2 / s (as s < 2), or {0, 3}: 2 / (1/r0 + 1) < 2 <= 2 / s. So the argmax set is exactly
    that cell, which holds the patch.
    """
    g = torch.Generator().manual_seed(0)
    h, w = 24, 36
    ref = torch.rand(3, h, w, generator=g)
    obj = torch.rand(3, 4, 8, generator=g)
    query = ref.clone()
    query[:, 2:6, 2:10] = obj
    with_obj = query.expand(3, -1, -1, -1) + 0.01 * torch.randn(3, 3, h, w, generator=g)
    unrelated = torch.rand(4, 3, h, w, generator=g)
    maps = torch.cat([ref[None], with_obj, unrelated])  # ids 0 (GT), 1-3, 4-7

    boxes = Grid5Proposals()(w, h)

    def features(images: torch.Tensor) -> torch.Tensor:
        return crop_boxes(images, boxes, (8, 8)).flatten(1).reshape(images.shape[0], len(boxes), -1)

    db = FeatureDatabase(torch.arange(8), features(maps))
    res = lcd_icd_scores_for(features(query[None])[0], db, [0])
    ranks = res.ranks[0]
    assert ranks[[1, 3, 4, 5]].tolist() == [1, 1, 1, 1]
    assert bool((ranks[[0, 2]] >= 4).all())

    loc = MinPooling()(HarmonicFusion()(boxes, res.ranks, h, w, worst_rank=db.num_entries))
    top = loc == loc.max()
    expected = torch.zeros(h, w, dtype=torch.bool)
    expected[0:8, 0:12] = True
    assert torch.equal(top, expected)
    assert bool(top[2:6, 2:10].all())
    assert float(loc[0, 0]) >= 4.0
