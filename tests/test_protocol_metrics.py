"""LCD metrics, pixel AUROC / AP and per-query candidate sampling of the evaluation protocol."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from sklearn.metrics import average_precision_score, roc_auc_score

from lcdicd_zoo.data.format_v1 import ImageRecord, Pair, make_benchmark
from lcdicd_zoo.evaluation import (
    CandidateSampler,
    PixelHistogram,
    ProtocolInputError,
    benchmark_boxes,
    benchmark_sizes,
    box_mask,
    evaluate_pixels,
    evaluate_topx,
    lcd_metrics,
    sample_candidate_sets,
    sample_candidates,
)

# ---------------------------------------------------------------------------------------- LCD


def test_lcd_recall_and_mean_rank_by_hand() -> None:
    """q1 [5, 3, 9], GT 5 -> rank 1; q2 [2, 8, 4, 6, 7, 1], GT 6 -> rank 4; q3 [1, 2], GT 9 -> not
    returned (None, a miss); q4 ids 100..111, GT 110 -> rank 11.
    recall@1 = 1/4 = 25 %, recall@5 = 2/4 = 50 %, recall@10 = 2/4 = 50 %, recall@12 = 3/4 = 75 %;
    mean rank over returned GTs = (1 + 4 + 11) / 3 = 16/3; n_missing = 1."""
    hyps = {1: [5, 3, 9], 2: [2, 8, 4, 6, 7, 1], 3: [1, 2], 4: torch.arange(100, 112)}
    refs = {1: 5, 2: 6, 3: 9, 4: 110, 99: 1}
    res = lcd_metrics(hyps, refs, ks=(1, 5, 10, 12))
    assert res.ranks == {1: 1, 2: 4, 3: None, 4: 11}
    assert res.recall_at == {1: 25.0, 5: 50.0, 10: 50.0, 12: 75.0}
    assert res.mean_rank == pytest.approx(16 / 3)
    assert res.n_missing == 1 and res.n_queries == 4


def test_lcd_bad_inputs() -> None:
    with pytest.raises(ProtocolInputError, match="no queries"):
        lcd_metrics({}, {})
    with pytest.raises(ProtocolInputError, match="query 1: no GT"):
        lcd_metrics({1: [2]}, {})
    with pytest.raises(ProtocolInputError, match="query 1: .*duplicate"):
        lcd_metrics({1: [2, 2]}, {1: 2})
    assert lcd_metrics({1: [3]}, {1: 2}).mean_rank is None


# ------------------------------------------------------------------------------------- pixels


def small_pixel_case(seed: int = 0) -> tuple[dict, dict]:
    gen = torch.Generator().manual_seed(seed)
    boxes = {
        1: torch.tensor([[2.0, 3.0, 10.0, 8.0]]),
        2: torch.tensor([[0.0, 0.0, 6.5, 4.2], [20.0, 10.0, 9.0, 9.0]]),
        3: torch.zeros(0, 4),
    }
    maps = {q: torch.rand(20, 30, generator=gen) for q in boxes}
    return maps, boxes


def labels_and_scores(maps: dict, boxes: dict) -> tuple[np.ndarray, np.ndarray]:
    y = np.concatenate([box_mask(boxes[q], *maps[q].shape).flatten().numpy() for q in sorted(maps)])
    s = np.concatenate([maps[q].flatten().double().numpy() for q in sorted(maps)])
    return y, s


def test_pixel_oracle_and_inverted_oracle() -> None:
    """Oracle (1 inside boxes): AUROC = AP = 1. Inverted oracle: AUROC = 0; AP = prevalence P/(P+N)
    (every positive sits in the lowest bin, tied with no negative, so precision there is P/(P+N)).
    Positives: [2, 3, 10, 8] -> 10 x 8 = 80 px; [0, 0, 6.5, 4.2] -> cols 0..5 (centre 6.5 is not
    < 6.5), rows 0..3 -> 24 px; [20, 10, 9, 9] -> 81 px; P = 185 of 3 x 600 pixels."""
    _, boxes = small_pixel_case()
    oracle = {q: box_mask(b, 20, 30).float() for q, b in boxes.items()}
    res = evaluate_pixels(oracle, boxes)
    assert res.auroc == 1.0 and res.ap == 1.0
    assert res.n_pos == 80 + 24 + 81 and res.n_pos + res.n_neg == 3 * 600
    inv = evaluate_pixels({q: 1 - m for q, m in oracle.items()}, boxes)
    assert inv.auroc == 0.0
    assert inv.ap == pytest.approx(res.n_pos / (res.n_pos + res.n_neg))


def test_pixel_metrics_match_sklearn() -> None:
    """Few distinct scores (quarters: no two distinct values share a bin): equal to sklearn exactly.
    Continuous scores: within the reported binning bound (AUROC) and 1e-3 (AP)."""
    maps, boxes = small_pixel_case(1)
    coarse = {q: torch.round(m * 4) / 4 for q, m in maps.items()}
    y, s = labels_and_scores(coarse, boxes)
    res = evaluate_pixels(coarse, boxes)
    assert res.auroc == pytest.approx(roc_auc_score(y, s), abs=1e-12)
    assert res.ap == pytest.approx(average_precision_score(y, s), abs=1e-12)
    y, s = labels_and_scores(maps, boxes)
    res = evaluate_pixels(maps, boxes, num_bins=4096)
    assert abs(res.auroc - roc_auc_score(y, s)) <= res.auroc_bin_bound + 1e-12
    assert res.ap == pytest.approx(average_precision_score(y, s), abs=1e-3)


def test_pixel_metrics_scale_free_and_order_free() -> None:
    """A monotone rescaling of every map (x -> 1000 x + 7) and a different query order give the same
    numbers: bins follow the global range, never the labels."""
    maps, boxes = small_pixel_case(2)
    a = evaluate_pixels(maps, boxes)
    b = evaluate_pixels({q: maps[q] * 1000 + 7 for q in reversed(list(maps))}, boxes)
    assert a.auroc == pytest.approx(b.auroc, abs=1e-9) and a.ap == pytest.approx(b.ap, abs=1e-9)
    hist = PixelHistogram(0.0, 1.0, 16)
    hist.add(1, torch.full((4, 4), 5.0), torch.tensor([[0.0, 0.0, 2.0, 2.0]]))  # above range: last bin
    assert int(hist.counts[2 * 15 + 1]) == 4 and int(hist.counts[2 * 15]) == 12


def test_pixel_bad_inputs() -> None:
    maps, boxes = small_pixel_case()
    maps[2][1, 1] = float("nan")
    with pytest.raises(ProtocolInputError, match="query 2: LoC map has non-finite"):
        evaluate_pixels(maps, boxes)
    with pytest.raises(ProtocolInputError, match="query 1: LoC map has shape"):
        evaluate_pixels({1: torch.zeros(5, 5)}, {1: boxes[1]}, sizes={1: (20, 30)})
    with pytest.raises(ProtocolInputError, match="empty"):
        evaluate_pixels({}, {})
    # with a given range there is no first pass: the maps are still validated at this boundary
    with pytest.raises(ProtocolInputError, match="query 2: LoC map has non-finite"):
        evaluate_pixels(maps, boxes, range_=(0.0, 1.0))
    with pytest.raises(ProtocolInputError, match="query 1: LoC map has shape"):
        evaluate_pixels({1: torch.zeros(5, 5)}, {1: boxes[1]}, sizes={1: (20, 30)}, range_=(0.0, 1.0))


# -------------------------------------------------------------------------------- candidates


def candidates_benchmark():
    """Map: 20 places x 5 images (ids 100..199, place = (id - 100) // 5), 10 place-less distractors
    (ids 300..309), and id 400 with the same file as query 1000. Queries: 1000 at place 3, GT 115
    (place 3); 1001 with place None, GT 137 (place 7); 1002 at place 5, GT 125."""
    images = [ImageRecord(i, f"map/{i}.png", 32, 24, "SU", (i - 100) // 5, "map") for i in range(100, 200)]
    images += [ImageRecord(i, f"distractor/{i}.png", 32, 24, "WI", None, "map") for i in range(300, 310)]
    images += [ImageRecord(400, "query/1000.png", 32, 24, "WI", 11, "map")]
    images += [
        ImageRecord(1000, "query/1000.png", 32, 24, "WI", 3, "query"),
        ImageRecord(1001, "query/1001.png", 32, 24, "WI", None, "query"),
        ImageRecord(1002, "query/1002.png", 32, 24, "AU", 5, "query"),
    ]
    pairs = [Pair(1000, 115), Pair(1001, 137), Pair(1002, 125)]
    return make_benchmark(Path("/nonexistent"), {"name": "candidates"}, images, [], [], pairs)


def test_candidate_rules() -> None:
    """N = 20: 20 ids, the GT included, no image of the query's or the GT's place, never the query's
    own file (id 400 shares it), sorted ids. Eligible for 1000: 111 map images - GT - 4 other place-3
    images - id 400 = 105."""
    bench = candidates_benchmark()
    place = {im.id: im.place for im in bench.images}
    sets = sample_candidate_sets(bench, n=20, seed=0)
    for qid, cands in sets.items():
        gt = bench.reference_of(qid)
        assert len(cands) == len(set(cands)) == 20 and gt in cands and cands == sorted(cands)
        banned = {p for p in (bench.image(qid).place, bench.image(gt).place) if p is not None}
        assert all(place[i] not in banned for i in cands if i != gt)
        assert all(bench.image(i).file_name != bench.image(qid).file_name for i in cands)
        assert all(bench.image(i).role == "map" for i in cands)
    sampler = CandidateSampler(bench, n=20)
    assert sampler.eligible(1000).size == 105
    assert 400 not in sampler.eligible(1000) and 400 in sampler.eligible(1002)
    assert not any(135 <= i < 140 for i in sampler.eligible(1001))  # the GT's place 7 is excluded
    assert len(sample_candidates(bench, 1000, n="all")) == 106


def test_candidates_deterministic_and_order_independent() -> None:
    bench = candidates_benchmark()
    a = sample_candidate_sets(bench, [1000, 1001, 1002], n=30, seed=4)
    b = sample_candidate_sets(bench, [1002, 1000], n=30, seed=4)
    assert a[1000] == b[1000] and a[1002] == b[1002]
    assert a[1001] == sample_candidates(bench, 1001, n=30, seed=4)
    assert sample_candidates(bench, 1000, n=30, seed=5) != a[1000]
    assert a[1000] != a[1002]  # seeded per query, not one draw reused


def test_candidate_errors() -> None:
    bench = candidates_benchmark()
    with pytest.raises(ProtocolInputError, match=r"query 1000: .*needs 199 .*only 105 of the 111"):
        sample_candidates(bench, 1000, n=200)
    with pytest.raises(ProtocolInputError, match="positive integer"):
        sample_candidates(bench, 1000, n=0)
    with pytest.raises(ProtocolInputError, match="query 115: image has role 'map'"):
        sample_candidates(bench, 115)
    with pytest.raises(ProtocolInputError, match="empty"):
        sample_candidate_sets(bench, [])


# ------------------------------------------------------------------------ benchmark adapters


def test_benchmark_adapters_drive_the_protocol(small_benchmark: Path) -> None:
    """The conftest benchmark: query 20 has 2 boxes, query 21 one full-image box (40x30). An oracle
    built from the boxes scores 100 % at X = 100 (every cell selected)."""
    from lcdicd_zoo.data.format_v1 import load_benchmark

    bench = load_benchmark(small_benchmark)
    boxes, sizes = benchmark_boxes(bench), benchmark_sizes(bench)
    assert sizes == {20: (30, 40), 21: (30, 40)} and boxes[20].shape == (2, 4)
    maps = {q: box_mask(b, *sizes[q]).float() for q, b in boxes.items()}
    res = evaluate_topx(maps, boxes, sizes=sizes, fractions=(100,))
    assert res.accuracy[100] == {0.5: 100.0, 0.25: 100.0} and res.n_objects == 3
