"""Index backends (docs/architecture.md §6.8): ``exact`` (GEMM) gives the dense cdist path's hypotheses,
scores and ranks exactly; ``faiss`` flat agrees with exact where its depth reaches; hand-worked cases."""

from __future__ import annotations

import pytest
import torch

from lcdicd_zoo.retrieval import FeatureDatabase
from lcdicd_zoo.retrieval.index import DenseIndex, ExactIndex, FaissIndex, NBNNWeights, gemm_tolerance

W = NBNNWeights()


def _search(index, db, q, y=5, **kw):
    index.build(db)
    found = index.lcd(q, y, kw.pop("weights", W), **kw)
    return found, index.ranks(found)


def _random_db(m=300, n=6, d=64, seed=0, dup=True):
    g = torch.Generator().manual_seed(seed)
    feats = torch.randn(m, n, d, generator=g)
    feats = feats / feats.norm(dim=2, keepdim=True)
    if dup:  # exact duplicates and ties: the cases where float rounding decides
        feats[7] = feats[3]
        feats[11, 2] = feats[5, 4]
    q = feats[3].clone() + 0.01 * torch.randn(n, d, generator=g)
    return FeatureDatabase(torch.arange(100, 100 + m), feats), q


def test_hand_worked_ranks_and_hypotheses() -> None:
    # 1-d features, 3 images x 2 parts; query parts x0 = 0 (full), x1 = 10
    feats = torch.tensor([[[0.0], [10.0]], [[1.0], [9.0]], [[5.0], [5.0]]])
    db = FeatureDatabase(torch.tensor([1, 2, 3]), feats)
    q = torch.tensor([[0.0], [10.0]])
    for index in (DenseIndex(), ExactIndex(chunk_entries=2)):
        found, ranks = _search(index, db, q, y=2, weights=NBNNWeights(1.0, 0.5))
        # S(1) = 0 + 0.5 * 0 = 0; S(2) = 1 + 0.5 * 1 = 1.5; S(3) = 5 + 2.5 = 7.5
        assert found.hypothesis_ids.tolist() == [1, 2]
        assert found.hypothesis_scores.tolist() == [0.0, 1.5]
        # part 0 distances: 0,10 | 1,9 | 5,5 -> image 1 best 0: rank 1; image 2 best 1: rank 2
        # part 1 distances: 10,0 | 9,1 | 5,5 -> image 1: rank 1; image 2: 1 + #(< 1) = 2
        assert ranks.tolist() == [[1, 1], [2, 2]]
        assert found.num_entries == 6


@pytest.mark.parametrize("squared", [False, True])
@pytest.mark.parametrize("dim", [16, 256])
def test_exact_equals_dense_bit_for_bit(squared: bool, dim: int) -> None:
    db, q = _random_db(d=dim, seed=dim)
    w = NBNNWeights(squared=squared)
    for allowed in (None, db.ids[::2].clone(), db.ids[torch.tensor([3, 7, 11, 5, 40, 41])]):
        allowed = None if allowed is None else allowed.sort().values
        for y in (1, 5, 50):
            ref, ref_r = _search(DenseIndex(), db, q, y, weights=w, allowed_ids=allowed)
            got, got_r = _search(ExactIndex(chunk_entries=100), db, q, y, weights=w, allowed_ids=allowed)
            assert torch.equal(ref.hypothesis_ids, got.hypothesis_ids)
            assert torch.equal(ref.hypothesis_scores, got.hypothesis_scores)
            assert torch.equal(ref_r, got_r)
            assert ref.num_entries == got.num_entries


def test_exact_ties_keep_database_order_and_gt_hypotheses() -> None:
    db, q = _random_db()
    q = db.feats[3].clone()  # image 3 and its duplicate 7 tie at score 0 (cdist on equal vectors)
    found, ranks = _search(ExactIndex(), db, q, y=3)
    assert found.hypothesis_ids[:2].tolist() == [103, 107]
    assert found.hypothesis_scores[:2].tolist() == [0.0, 0.0]
    assert ranks[:2].tolist() == [[1] * 6, [1] * 6]  # tied entries share the best rank
    ref, ref_r = _search(DenseIndex(), db, q, hypothesis_ids=[150, 107])
    got, got_r = _search(ExactIndex(), db, q, hypothesis_ids=[150, 107])
    assert got.hypothesis_ids.tolist() == [150, 107]
    assert torch.equal(ref.hypothesis_scores, got.hypothesis_scores) and torch.equal(ref_r, got_r)


def test_exact_padded_database_and_growth() -> None:
    db, q = _random_db(m=40)
    valid = torch.ones(40, 6, dtype=torch.bool)
    valid[::3, 4:] = False
    padded = FeatureDatabase(db.ids, db.feats, valid)
    ref, ref_r = _search(DenseIndex(), padded, q, 8)
    got, got_r = _search(ExactIndex(chunk_entries=7), padded, q, 8)
    assert torch.equal(ref.hypothesis_ids, got.hypothesis_ids) and torch.equal(ref_r, got_r)
    grown = ExactIndex()
    for s in range(0, 40, 9):  # add() in pieces == build() at once
        grown.add(FeatureDatabase(db.ids[s : s + 9], db.feats[s : s + 9]))
    found = grown.lcd(q, 8, W)
    ref, ref_r = _search(DenseIndex(), db, q, 8)
    assert torch.equal(found.hypothesis_ids, ref.hypothesis_ids) and torch.equal(grown.ranks(found), ref_r)


def test_gemm_tolerance_bounds_the_measured_error() -> None:
    db, q = _random_db(m=2000, d=1024, dup=False)
    flat = db.feats.reshape(-1, 1024)
    gemm = (q.square().sum(1, keepdim=True) + flat.square().sum(1) - 2 * q @ flat.T).clamp_min(0)
    ref = torch.cdist(q.double(), flat.double()).square()
    bound = gemm_tolerance(1024) * (q.square().sum(1, keepdim=True) + flat.square().sum(1))
    assert ((gemm.double() - ref).abs() <= bound).all()


def _ragged_db(m=60, d=32, seed=0, max_parts=9):
    """Images with 1..max_parts parts (box 0 always), a duplicate image, a query of 11 parts."""
    g = torch.Generator().manual_seed(seed)
    counts = torch.randint(1, max_parts + 1, (m,), generator=g)
    parts = [torch.nn.functional.normalize(torch.randn(int(c), d, generator=g), dim=1) for c in counts]
    parts[9] = parts[4].clone()  # a tie
    q = torch.cat([parts[4][:1], torch.randn(10, d, generator=g) * 0.3]) + 0.01
    return FeatureDatabase.from_parts(torch.arange(200, 200 + m), parts), parts, q


def test_ragged_database_is_padded_with_a_mask() -> None:
    """Counts [2, 1, 3] -> n = 3 slots; valid rows [T T F], [T F F], [T T T]; padded slots are zero;
    equal counts give no mask at all (the grid5 layout)."""
    parts = [torch.ones(2, 4), 2 * torch.ones(1, 4), 3 * torch.ones(3, 4)]
    db = FeatureDatabase.from_parts([5, 6, 7], parts)
    assert db.valid.tolist() == [[True, True, False], [True, False, False], [True, True, True]]
    assert db.counts.tolist() == [2, 1, 3] and db.num_entries == 6 and db.num_parts == 3
    assert db.feats[1, 1:].abs().sum() == 0 and torch.equal(db.parts(0), parts[0])
    assert FeatureDatabase.from_parts([1, 2], [torch.ones(6, 4), torch.ones(6, 4)]).valid is None


def test_ragged_nbnn_and_ranks_hand_worked() -> None:
    """1-d; map A = {0, 10}, B = {1} (one part), C = {5, 5, 5}; query x = [0, 10, 4] (3 parts).
    paper_total: each OPR weighs 0.05 * 5 / 2 = 0.125; per_part: 0.05.
    Nearest: A: 0, 0, 4 -> S = 0 + .125 * 4 = 0.5; B: 1, 9, 3 -> 1 + .125 * 12 = 2.5;
    C: 5, 5, 1 -> 5 + .125 * 6 = 5.75. Ranks of B among the 6 real entries [0, 10, 1, 5, 5, 5]:
    j0 (|0 - e|: 0 10 1 5 5 5) B's 1 -> 1 + #{0} = 2; j1 (10 0 9 5 5 5) B's 9 -> 1 + 4 = 5;
    j2 (4 6 3 1 1 1) B's 3 -> 1 + 3 = 4. The worst rank is 6, the real entries."""
    db = FeatureDatabase.from_parts(
        [1, 2, 3], [torch.tensor([[0.0], [10.0]]), torch.tensor([[1.0]]), torch.tensor([[5.0], [5.0], [5.0]])]
    )
    q = torch.tensor([[0.0], [10.0], [4.0]])
    for index in (DenseIndex(), ExactIndex(chunk_entries=2)):
        found, ranks = _search(index, db, q, y=3, weights=NBNNWeights(opr_weighting="paper_total"))
        assert found.hypothesis_ids.tolist() == [1, 2, 3]
        assert found.hypothesis_scores.tolist() == [0.5, 2.5, 5.75]
        assert ranks[1].tolist() == [2, 5, 4] and found.num_entries == 6
        per_part, _ = _search(index, db, q, y=3, weights=NBNNWeights())
        assert per_part.hypothesis_scores.tolist() == pytest.approx([0.2, 1.6, 5.3])


def _naive(parts, ids, q, w_full, w_opr, hyp):
    """Per image, per real part: NBNN and ranks by definition (loops: the reference)."""
    scores = []
    for p in parts:
        d = torch.cdist(q.double(), p.double())  # (n_q, n_m)
        near = d.amin(dim=1)
        scores.append(float(w_full * near[0] + w_opr * near[1:].sum()))
    every = torch.cat([torch.cdist(q.double(), p.double()) for p in parts], dim=1)  # (n_q, L) real only
    ranks = []
    for h in hyp:
        t = torch.cdist(q.double(), parts[ids.index(h)].double()).amin(dim=1)
        ranks.append([1 + int((every[j] < t[j]).sum()) for j in range(q.shape[0])])
    return scores, ranks


@pytest.mark.parametrize("weighting", ["paper_total", "per_part"])
def test_ragged_search_matches_a_naive_loop_and_exact_is_bit_identical(weighting: str) -> None:
    db, parts, q = _ragged_db()
    w = NBNNWeights(opr_weighting=weighting)
    ids = db.ids.tolist()
    for allowed in (None, db.ids[::2].clone(), db.ids[torch.tensor([4, 9, 30, 31, 50])]):
        ref, ref_r = _search(DenseIndex(), db, q, 6, weights=w, allowed_ids=allowed)
        got, got_r = _search(ExactIndex(chunk_entries=50), db, q, 6, weights=w, allowed_ids=allowed)
        assert torch.equal(ref.hypothesis_ids, got.hypothesis_ids)
        assert torch.equal(ref.hypothesis_scores, got.hypothesis_scores) and torch.equal(ref_r, got_r)
        keep = list(range(len(ids))) if allowed is None else [ids.index(i) for i in allowed.tolist()]
        sub_parts, sub_ids = [parts[k] for k in keep], [ids[k] for k in keep]
        scores, ranks = _naive(sub_parts, sub_ids, q, 1.0, w.opr(q.shape[0]), ref.hypothesis_ids.tolist())
        assert ref.hypothesis_scores.tolist() == pytest.approx(sorted(scores)[:6], abs=1e-5)
        assert ref_r.tolist() == ranks
        assert ref.num_entries == sum(p.shape[0] for p in sub_parts)


def test_ragged_growth_equals_one_build() -> None:
    """add() of pieces of other widths (unpadded ones among them) == build() of the whole ragged map."""
    db, parts, q = _ragged_db(m=40)
    ids = db.ids.tolist()
    pieces = [(0, 3), (3, 4), (4, 11), (11, 12), (12, 40)]
    for cls in (DenseIndex, ExactIndex):
        grown = cls()
        for s, e in pieces:
            grown.add(FeatureDatabase.from_parts(ids[s:e], parts[s:e]))
        view = grown.database
        assert torch.equal(view.feats, db.feats) and torch.equal(view.valid, db.valid)
        found = grown.lcd(q, 8, W)
        ref, ref_r = _search(cls(), db, q, 8)
        assert torch.equal(found.hypothesis_ids, ref.hypothesis_ids)
        assert torch.equal(found.hypothesis_scores, ref.hypothesis_scores)
        assert torch.equal(grown.ranks(found), ref_r)


faiss = pytest.importorskip("faiss", reason='faiss-cpu not installed: pip install -e ".[faiss]"')


def test_faiss_flat_matches_exact_within_depth() -> None:
    db, q = _random_db(dup=False)
    depth = db.num_entries  # the whole map listed: flat kNN is exhaustive
    for allowed in (None, db.ids[::3].clone()):
        ref, ref_r = _search(ExactIndex(), db, q, 10, allowed_ids=allowed)
        got, got_r = _search(FaissIndex("flat", depth=depth), db, q, 10, allowed_ids=allowed)
        assert torch.equal(ref.hypothesis_ids, got.hypothesis_ids)
        # rescored by cdist: equal up to the float sum's rounding
        assert torch.allclose(ref.hypothesis_scores, got.hypothesis_scores, rtol=0, atol=1e-6)
        assert torch.equal(got_r, ref_r)  # listed distances recomputed exactly
        assert ref.num_entries == got.num_entries


def test_faiss_rank_is_capped_at_depth_plus_one() -> None:
    db, q = _random_db(dup=False)
    ref, ref_r = _search(ExactIndex(), db, q, 10)
    got, got_r = _search(FaissIndex("flat", depth=20), db, q, 10)
    assert torch.equal(ref.hypothesis_ids[:1], got.hypothesis_ids[:1])  # the true match is found
    rows = [
        ref.hypothesis_ids.tolist().index(i) for i in got.hypothesis_ids.tolist() if i in ref.hypothesis_ids
    ]
    hit = [
        got.hypothesis_ids.tolist().index(i) for i in got.hypothesis_ids.tolist() if i in ref.hypothesis_ids
    ]
    assert torch.equal(got_r[hit], torch.minimum(ref_r[rows], torch.tensor(21)))


@pytest.mark.parametrize("kind", ["ivf", "ivfpq", "hnsw"])
def test_faiss_approximate_kinds_find_the_true_match(kind: str) -> None:
    db, q = _random_db(m=400, dup=False)
    index = FaissIndex(kind, depth=50, nlist=8, nprobe=4, pq_m=8, pq_bits=4)
    found, ranks = _search(index, db, q, 5)
    assert found.hypothesis_ids[0].item() == 103
    assert ranks.shape == (5, 6) and ranks.min() >= 1 and ranks.max() <= 51


def test_faiss_flat_on_a_ragged_map_matches_exact() -> None:
    """Only real parts go into faiss; with the whole map listed flat equals exact; grown == built."""
    db, parts, q = _ragged_db()
    for allowed in (None, db.ids[::3].clone()):
        ref, ref_r = _search(ExactIndex(), db, q, 6, allowed_ids=allowed)
        got, got_r = _search(FaissIndex("flat", depth=db.num_entries), db, q, 6, allowed_ids=allowed)
        assert torch.equal(ref.hypothesis_ids, got.hypothesis_ids) and torch.equal(got_r, ref_r)
        assert torch.allclose(ref.hypothesis_scores, got.hypothesis_scores, rtol=0, atol=1e-6)
        assert ref.num_entries == got.num_entries
    grown = FaissIndex("flat", depth=db.num_entries)
    ids = db.ids.tolist()
    for s, e in [(0, 5), (5, 6), (6, 60)]:
        grown.add(FeatureDatabase.from_parts(ids[s:e], parts[s:e]))
    found = grown.lcd(q, 6, W)
    ref, ref_r = _search(ExactIndex(), db, q, 6)
    assert torch.equal(found.hypothesis_ids, ref.hypothesis_ids) and torch.equal(grown.ranks(found), ref_r)
