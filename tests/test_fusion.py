"""Box-space rank fusion and hypothesis pooling: hand-worked pixels, a naive per-pixel reference, pooling on
the box grid against pooling the pixel maps, and an end-to-end check with coordinate-faithful features
(proposals -> crops -> ranks -> LoC)."""

from __future__ import annotations

import math
import statistics
from pathlib import Path

import pytest
import torch
from hydra.utils import instantiate
from omegaconf import OmegaConf

from lcdicd_zoo.features.thumbnail import ThumbnailFeature
from lcdicd_zoo.fusion import (
    ArithmeticFusion,
    BordaFusion,
    CombMNZFusion,
    CombSUMFusion,
    GeometricFusion,
    HarmonicFusion,
    ISRFusion,
    MaxFusion,
    MeanPooling,
    MedianFusion,
    MinFusion,
    MinPooling,
    RRFFusion,
    ScoreWeightedPooling,
    Top1Pooling,
    arithmetic_fusion,
    fuse_and_pool,
    harmonic_fusion,
)
from lcdicd_zoo.models.lcdicd.detector import LCDICDDetector
from lcdicd_zoo.proposals import Grid5Proposals, crop_boxes
from lcdicd_zoo.retrieval import FeatureDatabase, lcd_icd_scores_for

RULES = {
    "harmonic": HarmonicFusion(),
    "arithmetic": ArithmeticFusion(),
    "geometric": GeometricFusion(),
    "min": MinFusion(),
    "max": MaxFusion(),
    "median": MedianFusion(),
    "rrf": RRFFusion(),
    "rrf_k5": RRFFusion(k=5),
    "isr": ISRFusion(),
    "borda": BordaFusion(),
    "combsum": CombSUMFusion(),
    "combmnz": CombMNZFusion(),
}
POOLINGS = {
    "min": MinPooling(),
    "mean": MeanPooling(),
    "score_weighted": ScoreWeightedPooling(),
    "score_weighted_t1": ScoreWeightedPooling(temperature=1.0),
    "top1": Top1Pooling(),
}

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


def _columns(fusion, ranks: list[int], worst_rank: int = 12) -> torch.Tensor:
    """LoC of the five columns of TWO_BOXES (both rows checked alike) for ranks [A, B]."""
    loc = fusion(TWO_BOXES, torch.tensor([ranks]), 2, 5, worst_rank=worst_rank)
    assert loc.shape == (1, 2, 5) and torch.equal(loc[0, 0], loc[0, 1])
    return loc[0, 0]


def test_geometric_two_overlapping_boxes() -> None:
    """Ranks A = 1, B = 3: columns [1, sqrt(1 * 3) = 1.732, 1.732, 3, 12 (uncovered: the worst rank)]."""
    assert torch.allclose(_columns(GeometricFusion(), [1, 3]), torch.tensor([1, 3**0.5, 3**0.5, 3, 12]))


def test_min_max_median_two_overlapping_boxes() -> None:
    """Ranks A = 1, B = 3; columns 1-2 hold both: min 1, max 3, median (1 + 3) / 2 = 2 (even count: the
    mean of the middle two). Columns 0 / 3 hold one box (its rank), column 4 none (the worst rank 12)."""
    assert torch.equal(_columns(MinFusion(), [1, 3]), torch.tensor([1.0, 1, 1, 3, 12]))
    assert torch.equal(_columns(MaxFusion(), [1, 3]), torch.tensor([1.0, 3, 3, 3, 12]))
    assert torch.equal(_columns(MedianFusion(), [1, 3]), torch.tensor([1.0, 2, 2, 3, 12]))


def test_min_max_median_three_nested_boxes() -> None:
    """The nested layout of test_three_nested_boxes_harmonic (full 4x4 rank 4, left half rank 2, top-left
    pixel rank 1): pixel (0, 0) holds {4, 2, 1}: min 1, max 4, median 2 (odd count: the middle one); the
    rest of the left half {4, 2}: min 2, max 4, median 3; the right half {4}: 4 for all three."""
    boxes = torch.tensor([[0.0, 0.0, 4.0, 4.0], [0.0, 0.0, 2.0, 4.0], [0.0, 0.0, 1.0, 1.0]])
    ranks = torch.tensor([[4, 2, 1]])
    for fusion, corner, left in [(MinFusion(), 1, 2), (MaxFusion(), 4, 4), (MedianFusion(), 2, 3)]:
        expected = torch.full((4, 4), 4.0)
        expected[:, :2] = left
        expected[0, 0] = corner
        assert torch.equal(fusion(boxes, ranks, 4, 4, worst_rank=99)[0], expected), fusion


def test_score_rules_two_overlapping_boxes() -> None:
    """Ranks A = 1, B = 3 of N = 12 entries; LoC = -(fused score), uncovered column 4 = 0 (no list).
    RRF (k = 60):   A -1/61,  both -(1/61 + 1/63),   B -1/63.
    RRF (k = 0):    A -1,     both -(1 + 1/3),       B -1/3.
    ISR:            A -1 * 1, both -2 * (1 + 1/9) = -20/9, B -1/9.
    Borda:          A -(12 - 1 + 1) = -12, both -(12 + 10) = -22, B -10.
    CombSUM:        normalised (12 - r) / 11: A 1, B 9/11 -> A -1, both -20/11, B -9/11.
    CombMNZ:        A -1 * 1, both -2 * 20/11 = -40/11, B -1 * 9/11."""
    cases = [
        (RRFFusion(), [-1 / 61, -(1 / 61 + 1 / 63), -(1 / 61 + 1 / 63), -1 / 63]),
        (RRFFusion(k=0), [-1, -4 / 3, -4 / 3, -1 / 3]),
        (ISRFusion(), [-1, -20 / 9, -20 / 9, -1 / 9]),
        (BordaFusion(), [-12, -22, -22, -10]),
        (CombSUMFusion(), [-1, -20 / 11, -20 / 11, -9 / 11]),
        (CombMNZFusion(), [-1, -40 / 11, -40 / 11, -9 / 11]),
    ]
    for fusion, covered in cases:
        assert torch.allclose(_columns(fusion, [1, 3]), torch.tensor([*covered, 0.0])), fusion


def test_every_rule_is_higher_for_worse_ranks() -> None:
    """One box, rank r of N = 12: every rule's LoC grows with r (higher = more likely changed), so the
    minimum over hypotheses keeps the best-matching one; CombSUM with N = 1 scores its only rank 1."""
    box = torch.tensor([[0.0, 0.0, 1.0, 1.0]])
    for name, fusion in RULES.items():
        loc = [float(fusion(box, torch.tensor([[r]]), 1, 1, worst_rank=12)) for r in range(1, 13)]
        assert all(a < b for a, b in zip(loc, loc[1:], strict=False)), (name, loc)
    assert float(CombSUMFusion()(box, torch.tensor([[1]]), 1, 1, worst_rank=1)) == -1.0
    with pytest.raises(ValueError, match="k must be >= 0"):
        RRFFusion(k=-1)


def test_score_weighted_and_top1_pooling() -> None:
    """Harmonic maps of test_hypotheses_at_once_and_pooling: h0 [1, 1.5, 1.5, 3, 12], h1 [2, 2, 2, 2, 12].
    NBNN distances S = [0.2, 0.3], temperature 0.1: weights softmax([-2, -3]) = [w0, w1],
    w0 = 1 / (1 + e^-1) = 0.7311, w1 = 0.2689 -> [w0 + 2 w1 = 1.2689, 1.5 w0 + 2 w1 = 1.6345, 1.6345,
    3 w0 + 2 w1 = 2.7311, 12]. top1 with S = [0.2, 0.3] is h0, with S = [0.3, 0.2] h1, with a tie h0."""
    harm = HarmonicFusion()(TWO_BOXES, torch.tensor([[1, 3], [2, 2]]), 2, 5, worst_rank=12)
    w0 = 1 / (1 + math.exp(-1))
    w1 = 1 - w0
    pooled = ScoreWeightedPooling(temperature=0.1)(harm, torch.tensor([0.2, 0.3]))
    expected = torch.tensor([w0 + 2 * w1, 1.5 * w0 + 2 * w1, 1.5 * w0 + 2 * w1, 3 * w0 + 2 * w1, 12])
    assert pooled.dtype == harm.dtype and torch.allclose(pooled, expected.expand(2, 5))
    assert torch.allclose(pooled[0, :4], torch.tensor([1.2689, 1.6345, 1.6345, 2.7311]), atol=1e-4)
    assert torch.equal(Top1Pooling()(harm, torch.tensor([0.2, 0.3])), harm[0])
    assert torch.equal(Top1Pooling()(harm, torch.tensor([0.3, 0.2])), harm[1])
    assert torch.equal(Top1Pooling()(harm, torch.tensor([0.2, 0.2])), harm[0])
    # the temperature's limits: top1 and the mean
    cold = ScoreWeightedPooling(temperature=1e-4)(harm, torch.tensor([0.2, 0.3]))
    hot = ScoreWeightedPooling(temperature=1e6)(harm, torch.tensor([0.2, 0.3]))
    assert torch.allclose(cold, harm[0]) and torch.allclose(hot, MeanPooling()(harm))
    # one map needs no scores (the GT-viewpoint setting); several do, of the right shape
    for pooling in POOLINGS.values():
        assert torch.equal(pooling(harm[:1], None), harm[0])
    for pooling in (ScoreWeightedPooling(), Top1Pooling()):
        with pytest.raises(ValueError, match="NBNN scores"):
            pooling(harm, None)
    with pytest.raises(ValueError, match="scores"):
        MinPooling()(harm, torch.tensor([0.1, 0.2, 0.3]))
    with pytest.raises(ValueError, match="temperature"):
        ScoreWeightedPooling(temperature=0)


@pytest.mark.parametrize("pooling", list(POOLINGS))
@pytest.mark.parametrize("rule", list(RULES))
def test_pooling_on_the_box_grid_equals_pooling_the_pixel_maps(rule: str, pooling: str) -> None:
    """fuse_and_pool (pool the (Y, rows, cols) cells, one gather) is bit-identical to pooling the (Y, H, W)
    maps (the path before it), on grid5 at 320 x 240 and on random boxes, with ties in the scores."""
    g = torch.Generator().manual_seed(11)
    fusion, pool = RULES[rule], POOLINGS[pooling]
    layouts = [(Grid5Proposals()(320, 240), 240, 320)]
    layouts += [(random_boxes(g, 13, 17, t), 13, 17) for t in range(4)]
    for boxes, h, w in layouts:
        for y in (1, 3, 10):
            ranks = torch.randint(1, 600, (y, boxes.shape[0]), generator=g)
            scores = torch.rand(y, generator=g).round(decimals=1)  # some equal scores
            old = pool(fusion(boxes, ranks, h, w, worst_rank=600), scores)
            new = fuse_and_pool(fusion, pool, boxes, ranks, h, w, worst_rank=600, scores=scores)
            assert new.shape == (h, w) and new.dtype == old.dtype and torch.equal(new, old)


class _Recording:
    """A pooling that records what the detector passes and pools by the minimum."""

    def __init__(self) -> None:
        self.calls: list[tuple[torch.Tensor, torch.Tensor | None]] = []

    def __call__(self, loc: torch.Tensor, scores: torch.Tensor | None = None) -> torch.Tensor:
        self.calls.append((loc, scores))
        return loc.amin(dim=0)


def test_the_detector_pools_the_cells_with_the_hypotheses_scores() -> None:
    """LCDICDDetector passes its hypotheses' NBNN scores and the (Y, rows, cols) cells of the query's box
    grid (grid5 at 32 x 24: 3 x 3 cells) to the pooling; its LoC equals pooling the (Y, H, W) maps."""
    g = torch.Generator().manual_seed(0)
    feature = ThumbnailFeature((4, 4))
    db = FeatureDatabase(torch.arange(7), torch.randn(7, 6, 4 * 4 * 3, generator=g))
    recording = _Recording()
    det = LCDICDDetector(Grid5Proposals(), feature, RRFFusion(), recording, n_hypotheses=4, progress=False)
    det.index.build(db)
    image = torch.rand(3, 24, 32, generator=g)
    pred = det.locate(image)
    ((cells, scores),) = recording.calls
    assert cells.shape == (4, 3, 3) and torch.equal(scores, pred.hypothesis_scores)
    boxes, feats = det.encode(image)
    found = det.index.lcd(feats, 4, det.weights)
    maps = RRFFusion()(boxes, det.index.ranks(found), 24, 32, worst_rank=found.num_entries)
    assert torch.equal(pred.loc, MinPooling()(maps, found.hypothesis_scores))


def test_pixel_membership_follows_the_centre_rule() -> None:
    """Box [0.6, 0, 2.4, 1] holds only the centre 1.5 (0.5 < 0.6, 2.5 >= 2.4): column 1 alone gets rank 2,
    the full-image box gives rank 4 elsewhere -> [4, 2 / (1/4 + 1/2) = 8/3, 4]."""
    boxes = torch.tensor([[0.0, 0.0, 3.0, 1.0], [0.6, 0.0, 2.4, 1.0]])
    loc = harmonic_fusion(boxes, torch.tensor([[4, 2]]), 1, 3, worst_rank=10)
    assert torch.allclose(loc[0, 0], torch.tensor([4.0, 8 / 3, 4.0]))


def naive_rule(rule: str, covering: list[float], worst: float) -> float:
    """One pixel's LoC from its covering ranks, straight from docs/architecture.md §6.5."""
    c, n = len(covering), worst
    if not covering:
        return worst if rule in ("harmonic", "arithmetic", "geometric", "min", "max", "median") else 0.0
    norm = [(n - r) / (n - 1) for r in covering]  # CombSUM / CombMNZ's min-max normalised scores
    return {
        "harmonic": lambda: c / sum(1 / r for r in covering),
        "arithmetic": lambda: sum(covering) / c,
        "geometric": lambda: math.exp(sum(math.log(r) for r in covering) / c),
        "min": lambda: min(covering),
        "max": lambda: max(covering),
        "median": lambda: statistics.median(covering),  # the mean of the middle two for an even count
        "rrf": lambda: -sum(1 / (60 + r) for r in covering),
        "rrf_k5": lambda: -sum(1 / (5 + r) for r in covering),
        "isr": lambda: -c * sum(1 / r**2 for r in covering),
        "borda": lambda: -sum(n - r + 1 for r in covering),
        "combsum": lambda: -sum(norm),
        "combmnz": lambda: -c * sum(norm),
    }[rule]()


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
                out[y, v, u] = naive_rule(rule, covering, worst)
    return out


def random_boxes(g: torch.Generator, h: int, w: int, trial: int) -> torch.Tensor:
    """1 to 6 random boxes, each holding a pixel centre; the full-image box first on even trials."""
    n = int(torch.randint(1, 7, (1,), generator=g))
    size = torch.tensor([w, h], dtype=torch.float64)
    lo = torch.rand(n, 2, generator=g, dtype=torch.float64) * (size + 3) - 3  # may start outside
    lo = torch.minimum(lo, size - 1)
    # at least 1 px inside the image on each axis, so every box holds a pixel centre
    hi = lo.clamp(min=0) + 1 + torch.rand(n, 2, generator=g, dtype=torch.float64) * size
    boxes = torch.cat([lo, hi], dim=1)
    if trial % 2 == 0:  # with the full-image box no pixel is uncovered
        boxes = torch.cat([torch.tensor([[0.0, 0.0, w, h]], dtype=torch.float64), boxes])
    return boxes


@pytest.mark.parametrize("rule", list(RULES))
def test_fusion_matches_naive_reference_on_random_boxes(rule: str) -> None:
    g = torch.Generator().manual_seed(3)
    h, w, y = 13, 17, 3
    for trial in range(12):
        boxes = random_boxes(g, h, w, trial)
        ranks = torch.randint(1, 50, (y, boxes.shape[0]), generator=g)
        if trial % 3 == 0:  # repeated ranks: ties for min / max / median
            ranks = torch.randint(1, 4, (y, boxes.shape[0]), generator=g)
        got = RULES[rule](boxes, ranks, h, w, worst_rank=60)
        assert got.shape == (y, h, w) and got.dtype == torch.get_default_dtype()
        expected = naive_fusion(boxes, ranks, h, w, 60.0, rule)
        assert torch.allclose(got.double(), expected, rtol=1e-6, atol=1e-5), (trial, boxes, ranks)


def test_yamls_instantiate_the_rules() -> None:
    """Every conf/fusion and conf/pooling file builds its class with the defaults of the class."""
    classes = {
        "fusion": {name: type(rule) for name, rule in RULES.items() if name != "rrf_k5"},
        "pooling": {name: type(p) for name, p in POOLINGS.items() if name != "score_weighted_t1"},
    }
    # the *_cells rules wrap a base rule (docs/architecture.md §6.16): checked against their own build
    from lcdicd_zoo.fusion.pixel_cue import CellCueFusion

    cells = {"harmonic_cells": CellCueFusion(HarmonicFusion()), "max_cells": CellCueFusion(MaxFusion())}
    for group, expected in classes.items():
        extra = cells if group == "fusion" else {}
        assert sorted(f.stem for f in (CONF / group).glob("*.yaml")) == sorted([*expected, *extra])
        for name, cls in expected.items():
            built = instantiate(OmegaConf.load(CONF / group / f"{name}.yaml"))
            assert type(built) is cls and built == cls(), (group, name)
        for name, rule in extra.items():
            assert instantiate(OmegaConf.load(CONF / group / f"{name}.yaml")) == rule, name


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


def test_box_grid_cache_stays_bounded_with_boxes_per_query() -> None:
    """Image-reading proposals (regions, gt) give every query its own boxes: the grid cache (keyed on
    the boxes) misses, stays at most 64 entries, and each result still equals the naive reference."""
    from lcdicd_zoo.fusion.rank_fusion import _query_grid

    g = torch.Generator().manual_seed(5)
    h, w = 11, 14
    _query_grid.cache_clear()
    for trial in range(80):
        boxes = torch.cat([random_boxes(g, h, w, 0), random_boxes(g, h, w, 1)])  # up to 13, counts vary
        ranks = torch.randint(1, 40, (2, boxes.shape[0]), generator=g)
        got = HarmonicFusion()(boxes, ranks, h, w, worst_rank=40)
        if trial % 20 == 0:
            expected = naive_fusion(boxes, ranks, h, w, 40.0, "harmonic")
            assert torch.allclose(got.double(), expected, rtol=1e-6, atol=1e-5)
    assert _query_grid.cache_info().currsize <= 64
