"""NBNN scores, hypotheses and per-part ranks on hand-worked toy maps and against naive references.

The toy map used throughout (1-D features, n = 2 parts per image, query part 0 = the full image):
A (id 10) parts [0, 10], B (id 11) parts [1, 5], C (id 12) parts [3, 3]; query parts q = [0, 4, 9].
Distances d[j, m, k] = |q_j - f_mk|:
    j=0 (q=0): A [0, 10]  B [1, 5]  C [3, 3]
    j=1 (q=4): A [4, 6]   B [3, 1]  C [1, 1]
    j=2 (q=9): A [9, 1]   B [8, 4]  C [6, 6]
Nearest part per image (min_k): j0: A 0, B 1, C 3; j1: A 4, B 1, C 1; j2: A 1, B 4, C 6.
"""

from __future__ import annotations

import pytest
import torch

from lcdicd_zoo.retrieval import (
    FeatureDatabase,
    entry_ranks,
    lcd_icd_scores,
    lcd_icd_scores_for,
    nbnn_scores,
    part_distances,
    part_ranks,
    top_hypotheses,
)

RANK_METHODS = ("count", "sort")


def toy() -> tuple[torch.Tensor, FeatureDatabase]:
    feats = torch.tensor([[[0.0], [10.0]], [[1.0], [5.0]], [[3.0], [3.0]]])
    return torch.tensor([[0.0], [4.0], [9.0]]), FeatureDatabase(torch.tensor([10, 11, 12]), feats)


def test_distances_are_one_cdist_reshaped() -> None:
    q, db = toy()
    d = part_distances(q, db.feats)
    assert d.shape == (3, 3, 2)
    assert d.tolist() == [
        [[0, 10], [1, 5], [3, 3]],
        [[4, 6], [3, 1], [1, 1]],
        [[9, 1], [8, 4], [6, 6]],
    ]


def test_nbnn_scores_hand_worked() -> None:
    """w_full = 1, w_opr = 0.5: A = 0 + .5 (4 + 1) = 2.5, B = 1 + .5 (1 + 4) = 3.5, C = 3 + .5 (1 + 6) = 6.5.
    Default w_opr = 1/20: A = 0 + 5/20 = 0.25, B = 1 + 5/20 = 1.25, C = 3 + 7/20 = 3.35.
    Squared (w_opr = .5): nearest^2 j0 [0, 1, 9], j1 [16, 1, 1], j2 [1, 16, 36] ->
    A = 0 + .5 * 17 = 8.5, B = 1 + .5 * 17 = 9.5, C = 9 + .5 * 37 = 27.5."""
    q, db = toy()
    d = part_distances(q, db.feats)
    assert nbnn_scores(d, 1.0, 0.5).tolist() == [2.5, 3.5, 6.5]
    assert torch.allclose(nbnn_scores(d), torch.tensor([0.25, 1.25, 3.35]))
    assert nbnn_scores(part_distances(q, db.feats, squared=True), 1.0, 0.5).tolist() == [8.5, 9.5, 27.5]
    # w_full weighs the full-image part only: w_full = 0 leaves .5 * (sum over parts j >= 1)
    assert nbnn_scores(d, 0.0, 0.5).tolist() == [2.5, 2.5, 3.5]


def test_top_hypotheses_ties_keep_database_order() -> None:
    """Scores [3, 1, 1, 0, 1]: best first 0 (row 3), then the tied 1s in row order 1, 2, 4."""
    rows, vals = top_hypotheses(torch.tensor([3.0, 1.0, 1.0, 0.0, 1.0]), 4)
    assert rows.tolist() == [3, 1, 2, 4] and vals.tolist() == [0, 1, 1, 1]
    rows, _ = top_hypotheses(torch.tensor([3.0, 1.0]), 10)  # Y clamped to M
    assert rows.tolist() == [1, 0]
    with pytest.raises(ValueError):
        top_hypotheses(torch.tensor([1.0]), 0)


def test_identical_images_tie_in_database_order() -> None:
    """Images 7 and 3 have the same features, so the same NBNN score: the one listed first wins."""
    q = torch.tensor([[0.0, 0.0], [1.0, 0.0]])
    same = torch.tensor([[0.0, 1.0], [1.0, 1.0]])
    far = torch.tensor([[9.0, 9.0], [8.0, 8.0]])
    for ids in ([7, 3, 5], [3, 7, 5]):
        db = FeatureDatabase(torch.tensor(ids), torch.stack([same, same, far]))
        res = lcd_icd_scores(q, db, n_hypotheses=2)
        assert res.hypothesis_ids.tolist() == ids[:2]
        assert res.hypothesis_scores[0] == res.hypothesis_scores[1]


def test_entry_ranks_with_ties_hand_worked() -> None:
    """Rank = 1 + #(strictly closer entries) in each row of 6 distances:
    j0 [A 0, 10 | B 1, 5 | C 3, 3] -> [1, 6 | 2, 5 | 3, 3]   (C's two 3s tie at 3; 5 is then 5th)
    j1 [A 4, 6 | B 3, 1 | C 1, 1]  -> [5, 6 | 4, 1 | 1, 1]   (three 1s tie at 1; 3 is then 4th)
    j2 [A 9, 1 | B 8, 4 | C 6, 6]  -> [6, 1 | 5, 2 | 3, 3]"""
    q, db = toy()
    r = entry_ranks(part_distances(q, db.feats))
    assert r.dtype == torch.int64
    assert r.tolist() == [
        [[1, 6], [2, 5], [3, 3]],
        [[5, 6], [4, 1], [1, 1]],
        [[6, 1], [5, 2], [3, 3]],
    ]


@pytest.mark.parametrize("method", RANK_METHODS)
def test_part_ranks_are_min_over_parts_hand_worked(method: str) -> None:
    """r_ij = min_k r_ijk from the table above: A [min(1,6), min(5,6), min(6,1)] = [1, 5, 1],
    B [2, 1, 2], C [3, 1, 3]. Hypotheses in any order (and repeated) come back row by row."""
    q, db = toy()
    d = part_distances(q, db.feats)
    r = part_ranks(d, torch.tensor([0, 1, 2, 0]), method=method)
    assert r.dtype == torch.int64 and r.shape == (4, 3)
    assert r.tolist() == [[1, 5, 1], [2, 1, 2], [3, 1, 3], [1, 5, 1]]
    assert torch.equal(r, entry_ranks(d)[:, [0, 1, 2, 0], :].amin(dim=2).T)


def naive_sorted_ranks(dist: torch.Tensor, hypotheses: list[int]) -> list[list[int]]:
    """Reference: per (h, j) sort the whole row in Python; rank of a value = first index holding it + 1."""
    n_q, _, n = dist.shape
    out = []
    for h in hypotheses:
        row_ranks = []
        for j in range(n_q):
            ordered = sorted(dist[j].flatten().tolist())
            row_ranks.append(min(ordered.index(dist[j, h, k].item()) + 1 for k in range(n)))
        out.append(row_ranks)
    return out


@pytest.mark.parametrize("method", RANK_METHODS)
@pytest.mark.parametrize("tied", [True, False])
def test_part_ranks_match_naive_sort_reference(method: str, tied: bool) -> None:
    """Random maps; ``tied`` uses integer features in {0, 1, 2}^2, so most distances tie."""
    g = torch.Generator().manual_seed(1 if tied else 2)
    for _ in range(10):
        m, n, n_q, dim = 7, 3, 4, (2 if tied else 16)
        if tied:
            feats = torch.randint(0, 3, (m, n, dim), generator=g).float()
            q = torch.randint(0, 3, (n_q, dim), generator=g).float()
        else:
            feats, q = torch.randn(m, n, dim, generator=g), torch.randn(n_q, dim, generator=g)
        hyps = torch.randint(0, m, (5,), generator=g)
        d = part_distances(q, feats)
        assert part_ranks(d, hyps, method=method).tolist() == naive_sorted_ranks(d, hyps.tolist())


def test_identical_vectors_are_at_distance_exactly_zero() -> None:
    """The exact cdist path: a query part equal to a map part is at 0.0, not ~1e-2 (matmul rounding), so
    an unchanged part ranks first among its exact copies' peers."""
    g = torch.Generator().manual_seed(0)
    feats = torch.rand(40, 6, 1024, generator=g) * 10
    d = part_distances(feats[17].clone(), feats)
    assert torch.all(d[torch.arange(6), 17, torch.arange(6)] == 0)
    assert part_ranks(d, torch.tensor([17])).tolist() == [[1] * 6]


def test_padded_database_ignores_invalid_slots() -> None:
    """B keeps part [1] only (slot 2 padded with 4.0, which would otherwise match q = 4 exactly):
    NBNN(B, w_opr = .5) = 1 + .5 (|4-1| + |9-1|) = 6.5. Ranks of B's one part among the 5 real entries:
    j0 [A 0, 10 | B 1 | C 3, 3] -> 1 + 1 = 2; j1 [A 4, 6 | B 3 | C 1, 1] -> 1 + 2 = 3;
    j2 [A 9, 1 | B 8 | C 6, 6] -> 1 + 3 = 4. (Unmasked, the pad would give j1 distance 0, rank 1.)"""
    q, db = toy()
    feats = db.feats.clone()
    feats[1, 1] = 4.0
    valid = torch.tensor([[True, True], [True, False], [True, True]])
    padded = FeatureDatabase(db.ids, feats, valid)
    assert padded.num_entries == 5
    res = lcd_icd_scores_for(q, padded, [11], w_opr=0.5)
    assert res.hypothesis_scores.tolist() == [6.5]
    assert res.ranks.tolist() == [[2, 3, 4]]


def test_lcd_icd_scores_hand_worked() -> None:
    """Y = 2, w_opr = .5: hypotheses A (2.5), B (3.5) with ranks [1, 5, 1], [2, 1, 2]; given the GT
    C: score 6.5, ranks [3, 1, 3]."""
    q, db = toy()
    res = lcd_icd_scores(q, db, n_hypotheses=2, w_full=1.0, w_opr=0.5)
    ids, scores, ranks = res  # a plain tuple too
    assert ids.tolist() == [10, 11] and scores.tolist() == [2.5, 3.5]
    assert ranks.tolist() == [[1, 5, 1], [2, 1, 2]]
    gt = lcd_icd_scores_for(q, db, torch.tensor([12]), w_opr=0.5)
    assert gt.hypothesis_ids.tolist() == [12]
    assert gt.hypothesis_scores.tolist() == [6.5]
    assert gt.ranks.tolist() == [[3, 1, 3]]


def test_one_cdist_per_query(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = []
    real = torch.cdist

    def counting(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(torch, "cdist", counting)
    q, db = toy()
    lcd_icd_scores(q, db, n_hypotheses=3)
    assert len(calls) == 1
    lcd_icd_scores_for(q, db, [11, 12])
    assert len(calls) == 2


def test_database_subset_and_validation() -> None:
    _, db = toy()
    sub = db.subset([12, 10])
    assert sub.ids.tolist() == [12, 10]
    assert torch.equal(sub.feats, db.feats[[2, 0]])
    assert (sub.num_images, sub.num_parts, sub.num_entries) == (2, 2, 4)
    with pytest.raises(KeyError, match="99"):
        db.subset([10, 99])
    with pytest.raises(ValueError, match="ids must be"):
        FeatureDatabase(torch.tensor([1, 2]), db.feats)
    with pytest.raises(ValueError, match="unique"):
        FeatureDatabase(torch.tensor([1, 1, 2]), db.feats)
    with pytest.raises(ValueError, match="feats must be"):
        FeatureDatabase(torch.tensor([1, 2, 3]), db.feats[:, 0])


def test_matmul_distances_agree_with_exact_and_give_the_same_search() -> None:
    """``mm`` (|x|^2 + |y|^2 - 2 x.y) matches cdist to float32 rounding on well-separated random features,
    squared or not, and yields the same hypotheses and ranks; unknown methods are refused."""
    g = torch.Generator().manual_seed(4)
    db = FeatureDatabase(torch.arange(30), torch.randn(30, 6, 64, generator=g))
    q = torch.randn(6, 64, generator=g)
    for squared in (False, True):
        exact = part_distances(q, db.feats, squared=squared)
        mm = part_distances(q, db.feats, squared=squared, method="mm", db_sq_norms=db.sq_norms)
        assert torch.allclose(mm, exact, rtol=1e-4, atol=1e-3)
    a = lcd_icd_scores(q, db, n_hypotheses=5)
    b = lcd_icd_scores(q, db, n_hypotheses=5, distance="mm")
    assert torch.equal(a.hypothesis_ids, b.hypothesis_ids) and torch.equal(a.ranks, b.ranks)
    with pytest.raises(ValueError, match="distance method"):
        part_distances(q, db.feats, method="faiss")
