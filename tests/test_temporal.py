"""Temporal consistency (docs/architecture.md §7.1): the top-fraction sets, the AUROC, the swap."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import torch

from lcdicd_zoo.detector import ChangeDetector, Prediction, Query
from lcdicd_zoo.evaluation.inputs import ProtocolInputError
from lcdicd_zoo.evaluation.protocol.locstore import LocStore
from lcdicd_zoo.evaluation.protocol.temporal import (
    TemporalSettings,
    auroc,
    swapped_query,
    temporal_consistency,
    top_set,
)
from lcdicd_zoo.registration.pair_warps import GTPairWarps


def test_top_set_takes_ties_at_the_kth_value() -> None:
    """values 5, 3, 3, 1 (all covered): f = 0.25 -> k = ceil(1.0) = 1, the 1st largest is 5 -> {5};
    f = 0.5 -> k = 2, the 2nd largest is 3 -> {5, 3, 3} (both 3s: ties at the k-th value are in);
    f = 0.3 -> k = ceil(1.2) = 2 -> the same three. With the last pixel uncovered and f = 1/3:
    n = 3, k = 1 -> {5}."""
    v = torch.tensor([[5.0, 3.0, 3.0, 1.0]])
    all_in = torch.ones_like(v, dtype=torch.bool)
    assert top_set(v, all_in, 0.25).tolist() == [[True, False, False, False]]
    assert top_set(v, all_in, 0.5).tolist() == [[True, True, True, False]]
    assert top_set(v, all_in, 0.3).tolist() == [[True, True, True, False]]
    cov = torch.tensor([[True, True, True, False]])
    assert top_set(v, cov, 1 / 3).tolist() == [[True, False, False, False]]
    assert not top_set(torch.tensor([[9.0, 0.0]]), torch.tensor([[False, True]]), 0.5)[0, 0]


def naive_auroc(scores: list[float], labels: list[bool]) -> float:
    """P(score of a positive > score of a negative) + 0.5 P(equal), over every (positive, negative) pair."""
    pos = [s for s, y in zip(scores, labels, strict=True) if y]
    neg = [s for s, y in zip(scores, labels, strict=True) if not y]
    wins = sum(1.0 if p > n else 0.5 if p == n else 0.0 for p, n in itertools.product(pos, neg))
    return wins / (len(pos) * len(neg))


def test_auroc_matches_the_pairwise_definition_with_ties() -> None:
    """Hand-worked: scores 0.1, 0.4, 0.35, 0.8 with labels 0, 0, 1, 1: of the 4 (pos, neg) pairs,
    0.35 beats 0.1 only and 0.8 beats both -> 3 / 4 = 0.75. Then random scores with many ties
    against the naive pairwise count; one class alone -> None."""
    assert auroc(torch.tensor([0.1, 0.4, 0.35, 0.8]), torch.tensor([0, 0, 1, 1])) == pytest.approx(0.75)
    rng = np.random.default_rng(0)
    for _ in range(5):
        s = rng.integers(0, 6, 60).astype(float)  # six values: ties everywhere
        y = rng.random(60) < 0.3
        assert auroc(torch.tensor(s), torch.tensor(y)) == pytest.approx(
            naive_auroc(list(s), list(y)), abs=1e-12
        )
    assert auroc(torch.tensor([0.3, 0.5]), torch.tensor([True, True])) is None


class RedChannel(ChangeDetector):
    """An asymmetric stand-in: LoC = the query's red channel (the reference is ignored)."""

    swaps = True

    def predict(self, query: Query) -> Prediction:
        return Prediction(loc=query.image[0].clone())


class Identity:
    """A warper that leaves maps where they are (every pixel covered)."""

    failed = 0

    def to_query(
        self, query_id: int, loc: torch.Tensor, size: tuple[int, int]
    ) -> tuple[torch.Tensor, torch.Tensor]:
        assert tuple(loc.shape) == size
        return loc.float(), torch.ones(size, dtype=torch.bool)


def forward_store(bench, detector: ChangeDetector, queries: list[int]) -> LocStore:
    from lcdicd_zoo.data.tensors import to_tensor

    store = LocStore()
    for q in queries:
        rec = bench.image(q)
        query = Query(
            rec,
            to_tensor(bench.load_image(rec)),
            torch.tensor([bench.reference_of(q)]),
            bench.reference_of(q),
        )
        store.put(q, detector.predict(query).loc.float())
    return store


def test_swapping_compares_the_query_map_with_the_reference_map(tiny_benchmark) -> None:
    """With the identity warp, the red-channel detector's forward map is the query's red channel and
    its swapped map the reference's: the IoU per pair is that of their top-20 % sets, computed here
    naively with numpy (sort, k-th value, set operations), and the two AUROCs are those of the two
    channels against the query's change regions."""
    from lcdicd_zoo.evaluation.metrics.regions import query_truth

    bench = tiny_benchmark
    queries = sorted(im.id for im in bench.by_role("query"))[:3]
    det = RedChannel()
    fwd = forward_store(bench, det, queries)
    candidates = {q: torch.tensor([bench.reference_of(q)]) for q in queries}
    res = temporal_consistency(
        "red", det, bench, queries, candidates, fwd, TemporalSettings(True, 0.2), Identity()
    )
    ious, fs, ss, ts = [], [], [], []
    for q in queries:
        a = fwd[q].numpy().ravel()
        b = np.asarray(bench.load_image(bench.reference_of(q)), dtype=np.float32)[..., 0].ravel() / 255.0
        k = math.ceil(0.2 * a.size)
        ta, tb = a >= np.sort(a)[::-1][k - 1], b >= np.sort(b)[::-1][k - 1]
        ious.append((ta & tb).sum() / (ta | tb).sum())
        fs.append(a), ss.append(b), ts.append(query_truth(bench, q).union.numpy().ravel())
    assert res.pairs == 3 and res.uncovered == 0 and res.unwarped == 0
    assert res.iou == pytest.approx(float(np.mean(ious)), abs=1e-6)
    labels = torch.tensor(np.concatenate(ts))
    assert res.auroc_forward == pytest.approx(auroc(torch.tensor(np.concatenate(fs)), labels), abs=1e-9)
    assert res.auroc_swapped == pytest.approx(auroc(torch.tensor(np.concatenate(ss)), labels), abs=1e-6)


def test_a_symmetric_method_agrees_with_itself(tiny_benchmark) -> None:
    """|q - r| (unregistered pixel_diff's core) is the same map whichever image comes first: with the
    identity warp, IoU = 1 and the two AUROCs are equal."""

    class AbsDiff(ChangeDetector):
        swaps = True

        def __init__(self, bench) -> None:
            self.bench = bench

        def predict(self, query: Query) -> Prediction:
            from lcdicd_zoo.data.tensors import to_tensor

            ref = to_tensor(self.bench.load_image(int(query.gt_reference_id)))
            return Prediction(loc=(query.image - ref).abs().mean(0))

    bench = tiny_benchmark
    queries = sorted(im.id for im in bench.by_role("query"))[:2]
    det = AbsDiff(bench)
    fwd = forward_store(bench, det, queries)
    candidates = {q: torch.tensor([bench.reference_of(q)]) for q in queries}
    res = temporal_consistency(
        "absdiff", det, bench, queries, candidates, fwd, TemporalSettings(True, 0.2), Identity()
    )
    assert res.iou == pytest.approx(1.0) and res.auroc_forward == pytest.approx(res.auroc_swapped)


def test_the_swapped_query_is_the_reference_given_the_query(tiny_benchmark) -> None:
    bench = tiny_benchmark
    q = sorted(im.id for im in bench.by_role("query"))[0]
    r = bench.reference_of(q)
    sq = swapped_query(bench, q, torch.tensor([7, r, 9]))
    assert sq.record.id == r and sq.gt_reference_id == q
    assert sq.database_ids.tolist() == [7, q, 9]
    assert tuple(sq.image.shape[-2:]) == (bench.image(r).height, bench.image(r).width)


def test_gt_pair_warps_register_each_pair_once_and_bring_maps_into_the_query_frame(tiny_benchmark) -> None:
    """The warped all-ones map is 1 exactly where the warper says the reference covers the query and
    0 elsewhere; a second call reuses the homography (one registration per pair)."""
    bench = tiny_benchmark
    q = sorted(im.id for im in bench.by_role("query"))[0]
    rec = bench.image(q)
    size = (rec.height, rec.width)
    warps = GTPairWarps(bench)
    ones, covered = warps.to_query(q, torch.ones(size), size)
    assert covered.dtype == torch.bool and covered.float().mean() > 0.5
    assert torch.equal(ones > 0.5, covered) if warps.homographies[q] is not None else bool(covered.all())
    first = warps.homographies[q]
    warps.to_query(q, torch.zeros(size[0] // 2, size[1] // 2), size)  # another size: resized first
    assert warps.homographies[q] is first and len(warps.homographies) == 1


def test_the_top_fraction_is_checked() -> None:
    with pytest.raises(ProtocolInputError, match="eval.temporal.top_fraction"):
        TemporalSettings(True, 0.0)
