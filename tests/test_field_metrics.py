"""The field's metrics: pixel P / R / F1 / IoU (global and per-image), F1max, AUPRO, box and mask AP.

Each has a case worked by hand in its docstring, and a naive reference (loops) or scikit-learn where
the implementation is vectorised.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch
from sklearn.metrics import f1_score, jaccard_score, precision_recall_curve, precision_score, recall_score

from lcdicd_zoo.evaluation.metrics.aupro import AUPROAccumulator, partial_auc
from lcdicd_zoo.evaluation.metrics.box_ap import (
    DetectionAccumulator,
    box_iou_matrix,
    detect_changes,
    region_iou_matrix,
    voc_ap,
    voc_true_positives,
)
from lcdicd_zoo.evaluation.metrics.pixel_confusion import PixelConfusion, ratios
from lcdicd_zoo.evaluation.metrics.regions import box_regions
from lcdicd_zoo.evaluation.metrics.thresholds import ScoreRange

T = torch.tensor


def _two_images() -> list[tuple[torch.Tensor, torch.Tensor]]:
    return [
        (T([[0.9, 0.2, 0.6], [0.1, 0.8, 0.4]], dtype=torch.float64), T([[1, 0, 1], [0, 0, 1]]).bool()),
        (T([[0.3, 0.7]], dtype=torch.float64), T([[0, 0]]).bool()),
    ]


# --------------------------------------------------------------------------------------- pixel P/R/F1


def test_pixel_confusion_by_hand() -> None:
    """Range [0.1, 0.9], tau 0.5 -> t = 0.5.
    Image 1: predicted 0.9, 0.6, 0.8; positives 0.9, 0.6, 0.4 -> TP 2, FP 1, FN 1: P = R = F1 = 2/3,
    IoU = 2/4. Image 2 (no change): predicted 0.7 -> TP 0, FP 1, FN 0: P = 0/1, R = 0/0 = 0, F1 = 0,
    IoU = 0.
    Global: TP 2, FP 2, FN 1 -> P = 1/2, R = 2/3, F1 = 4/7, IoU = 2/5.
    Per-image mean: P = R = F1 = (2/3 + 0)/2 = 1/3, IoU = (1/2 + 0)/2 = 1/4."""
    acc = PixelConfusion(ScoreRange(0.1, 0.9), tau=0.5, num_bins=1000)
    for loc, truth in _two_images():
        acc.add(loc, truth)
    r = acc.result()
    assert r.threshold == pytest.approx(0.5)
    assert r.global_ == pytest.approx({"precision": 1 / 2, "recall": 2 / 3, "f1": 4 / 7, "iou": 2 / 5})
    assert r.per_image == pytest.approx({"precision": 1 / 3, "recall": 1 / 3, "f1": 1 / 3, "iou": 1 / 4})
    assert (r.n_queries, r.n_queries_without_change) == (2, 1)


def test_global_convention_matches_sklearn_and_f1max_the_pr_curve() -> None:
    """Random maps with distinct scores (so no two share one of the 10^5 bins): the global ratios
    equal sklearn's on the flattened pixels; F1max equals the best F1 of sklearn's PR curve."""
    rng = np.random.default_rng(0)
    locs = [torch.from_numpy(rng.permutation(200)[: 12 * 10].reshape(12, 10) / 200.0) for _ in range(3)]
    truths = [torch.from_numpy(rng.random((12, 10)) < 0.3) for _ in range(3)]
    lo, hi = min(float(x.min()) for x in locs), max(float(x.max()) for x in locs)
    acc = PixelConfusion(ScoreRange(lo, hi), tau=0.4, num_bins=100_000)
    for loc, truth in zip(locs, truths, strict=True):
        acc.add(loc, truth)
    r = acc.result()
    y = torch.cat([t.flatten() for t in truths]).numpy()
    s = torch.cat([x.flatten() for x in locs]).numpy()
    pred = s >= lo + 0.4 * (hi - lo)
    assert r.global_["precision"] == pytest.approx(precision_score(y, pred, zero_division=0))
    assert r.global_["recall"] == pytest.approx(recall_score(y, pred, zero_division=0))
    assert r.global_["f1"] == pytest.approx(f1_score(y, pred, zero_division=0))
    assert r.global_["iou"] == pytest.approx(jaccard_score(y, pred, zero_division=0))
    p, rc, _ = precision_recall_curve(y, s)
    f1 = np.where(p + rc > 0, 2 * p * rc / np.maximum(p + rc, 1e-300), 0)
    assert r.f1max_global["f1"] == pytest.approx(f1.max())


def test_per_image_f1max_against_a_naive_threshold_loop() -> None:
    """Naive: for every candidate threshold (each distinct score, and one above all), the mean over
    images of the per-image F1 (0/0 = 0); its maximum is the per-image F1max."""
    rng = np.random.default_rng(3)
    locs = [torch.from_numpy(rng.permutation(500)[:48].reshape(6, 8) / 500.0) for _ in range(4)]
    truths = [torch.from_numpy(rng.random((6, 8)) < p) for p in (0.2, 0.5, 0.0, 0.1)]
    lo, hi = min(float(x.min()) for x in locs), max(float(x.max()) for x in locs)
    acc = PixelConfusion(ScoreRange(lo, hi), num_bins=100_000)
    for loc, truth in zip(locs, truths, strict=True):
        acc.add(loc, truth)
    best = 0.0
    for t in sorted({float(v) for x in locs for v in x.flatten()}) + [2.0]:
        f1s = []
        for loc, truth in zip(locs, truths, strict=True):
            pred = loc >= t
            tp = int((pred & truth).sum())
            fp, fn = int((pred & ~truth).sum()), int((~pred & truth).sum())
            f1s.append(2 * tp / (2 * tp + fp + fn) if 2 * tp + fp + fn else 0.0)
        best = max(best, sum(f1s) / len(f1s))
    assert acc.result().f1max_per_image["f1"] == pytest.approx(best)


def test_ratios_zero_division_is_zero() -> None:
    r = ratios(T([0]), T([0]), T([0]))
    assert all(float(v) == 0.0 for v in r.values())


# ---------------------------------------------------------------------------------------------- AUPRO


def test_aupro_by_hand() -> None:
    """One image 1x4, truth [1, 1, 0, 0] (one region of 2 px), LoC [0.9, 0.3, 0.6, 0.1].
    Thresholds from the top: 0.9 -> overlap 1/2, FPR 0; 0.6 -> 1/2, FPR 1/2; 0.3 -> 1, 1/2;
    0.1 -> 1, 1. Curve (0, 0), (0, 1/2), (1/2, 1/2), (1/2, 1), (1, 1).
    Up to FPR 0.3: the flat part at 1/2 -> area 0.3 * 1/2, / 0.3 = 0.5.
    Up to FPR 1: 1/2 * 1/2 + 1/2 * 1 = 0.75."""
    loc, truth = T([[0.9, 0.3, 0.6, 0.1]], dtype=torch.float64), T([[1, 1, 0, 0]]).bool()
    for limit, want in ((0.3, 0.5), (1.0, 0.75)):
        acc = AUPROAccumulator(ScoreRange(0.1, 0.9), num_bins=1000, fpr_limit=limit)
        acc.add(loc, truth)
        res = acc.result()
        assert res.aupro == pytest.approx(want) and res.n_regions == 1


def _naive_aupro(locs, truths, limit: float) -> float:
    """anomalib's definition with loops: per threshold (each distinct score, and above all), the
    mean over the 8-connected regions of their overlap and the FPR over all negatives."""
    from lcdicd_zoo.data.masks import components

    regions = []
    for i, t in enumerate(truths):
        n, lab, _ = components(t.numpy(), 8)
        regions += [(i, torch.from_numpy(lab == k)) for k in range(1, n + 1)]
    n_neg = sum(int((~t).sum()) for t in truths)
    pts = []
    for th in sorted({float(v) for x in locs for v in x.flatten()}, reverse=True):
        pro = np.mean([float(((locs[i] >= th) & m).sum()) / float(m.sum()) for i, m in regions])
        fpr = sum(int(((x >= th) & ~t).sum()) for x, t in zip(locs, truths, strict=True)) / n_neg
        pts.append((fpr, pro))
    fpr, pro = np.array([0.0] + [p[0] for p in pts]), np.array([0.0] + [p[1] for p in pts])
    return partial_auc(fpr, pro, limit)


def test_aupro_against_the_naive_definition() -> None:
    rng = np.random.default_rng(5)
    truths = []
    for _ in range(3):
        t = np.zeros((10, 12), bool)
        t[1:4, 1:5] = True
        t[6:9, rng.integers(0, 8) : 11] = True
        truths.append(torch.from_numpy(t))
    locs = [torch.from_numpy(rng.permutation(1000)[:120].reshape(10, 12) / 1000.0) for _ in range(3)]
    lo, hi = min(float(x.min()) for x in locs), max(float(x.max()) for x in locs)
    acc = AUPROAccumulator(ScoreRange(lo, hi), num_bins=100_000, fpr_limit=0.3)
    for loc, truth in zip(locs, truths, strict=True):
        acc.add(loc, truth)
    res = acc.result()
    assert res.n_regions == 6
    assert res.aupro == pytest.approx(_naive_aupro(locs, truths, 0.3))


# ------------------------------------------------------------------------------------------- box AP


def _blob_map(shape: tuple[int, int], blobs: list[tuple[int, int, int, int, float]]) -> torch.Tensor:
    loc = torch.zeros(shape, dtype=torch.float64)
    for x, y, w, h, s in blobs:
        loc[y : y + h, x : x + w] = s
    return loc


def test_detect_changes_by_hand() -> None:
    """Two blobs above 0.45 (one of them with a peak): boxes are their tight pixel boxes, scores
    their maxima."""
    loc = _blob_map((6, 12), [(0, 0, 4, 4, 0.5), (8, 1, 2, 3, 0.8)])
    loc[2, 1] = 0.9
    det = detect_changes(loc, 0.45)
    assert det.boxes.tolist() == [[0.0, 0.0, 4.0, 4.0], [8.0, 1.0, 2.0, 3.0]]
    assert det.scores.tolist() == [0.9, 0.8]


def test_box_ap_by_hand() -> None:
    """Image A: annotations G1 [0, 0, 4, 4], G2 [10, 0, 4, 4]; blobs [0, 0, 4, 4] score 0.9 (IoU 1,
    TP), [10, 0, 2, 4] score 0.8 (IoU 8/16 = 0.5, TP), [20, 0, 2, 2] score 0.7 (FP). Image B: G3
    [0, 0, 4, 4], blob [0, 0, 4, 4] score 0.6 (TP).
    Ranked: TP, TP, FP, TP of 3 objects: precision 1, 1, 2/3, 3/4; recall 1/3, 2/3, 2/3, 1.
    Envelope 1, 1, 3/4, 3/4 -> AP = 1/3 * 1 + 1/3 * 1 + 1/3 * 3/4 = 11/12."""
    a = _blob_map((6, 24), [(0, 0, 4, 4, 0.9), (10, 0, 2, 4, 0.8), (20, 0, 2, 2, 0.7)])
    b = _blob_map((6, 24), [(0, 0, 4, 4, 0.6)])
    ga = T([[0, 0, 4, 4], [10, 0, 4, 4]], dtype=torch.float64)
    gb = T([[0, 0, 4, 4]], dtype=torch.float64)
    acc = DetectionAccumulator(threshold=0.45, tau=0.5, iou_threshold=0.5, regions=True)
    acc.add(a, ga, box_regions(ga, 6, 24))
    acc.add(b, gb, box_regions(gb, 6, 24))
    res = acc.result()
    assert res.box_ap == pytest.approx(11 / 12)
    assert res.region_ap == pytest.approx(11 / 12)  # the regions are the boxes here
    assert (res.n_detections, res.n_objects) == (4, 3)


def _naive_voc(dets: list[tuple[np.ndarray, np.ndarray]], gts: list[np.ndarray], thr: float) -> float:
    """PASCAL VOC's loop: per image, detections by descending score take their best-IoU object if
    free; then the all-points AP of the pooled, ranked detections."""
    scores, matches = [], []
    for (boxes, s), g in zip(dets, gts, strict=True):
        order = np.argsort(-s, kind="stable")
        taken = np.zeros(len(g), bool)
        for k in order:
            scores.append(s[k])
            if len(g) == 0:
                matches.append(0)
                continue
            iou = box_iou_matrix(torch.from_numpy(boxes[k : k + 1]), torch.from_numpy(g))[0].numpy()
            j = int(np.argmax(iou))
            if iou[j] >= thr and not taken[j]:
                taken[j] = True
                matches.append(1)
            else:
                matches.append(0)
    n_gt = sum(len(g) for g in gts)
    order = np.argsort(-np.array(scores), kind="stable")
    m = np.array(matches)[order]
    tp, fp = np.cumsum(m == 1), np.cumsum(m == 0)
    prec, rec = tp / (tp + fp), tp / n_gt
    mpre = np.concatenate([[0], prec, [0]])
    mrec = np.concatenate([[0], rec, [1]])
    mpre = np.maximum.accumulate(mpre[::-1])[::-1]
    i = np.where(mrec[1:] != mrec[:-1])[0]
    return float(np.sum((mrec[i + 1] - mrec[i]) * mpre[i + 1]))


def test_voc_matching_and_ap_against_the_naive_loop() -> None:
    """Random boxes and scores, duplicates and misses included."""
    rng = np.random.default_rng(7)
    dets, gts = [], []
    for _ in range(6):
        g = np.c_[rng.uniform(0, 40, (3, 2)), rng.uniform(4, 12, (3, 2))]
        near = g[rng.integers(0, 3, 5)] + rng.normal(0, 1.5, (5, 4))
        near[:, 2:] = np.abs(near[:, 2:]) + 1
        far = np.c_[rng.uniform(0, 40, (2, 2)), rng.uniform(2, 8, (2, 2))]
        boxes = np.concatenate([near, far])
        dets.append((boxes, rng.permutation(7) / 7 + rng.integers(0, 3)))
        gts.append(g)
    tps, scores = [], []
    for (boxes, s), g in zip(dets, gts, strict=True):
        ious = box_iou_matrix(torch.from_numpy(boxes), torch.from_numpy(g))
        tps.append(voc_true_positives(torch.from_numpy(s), ious, 0.5))
        scores.append(torch.from_numpy(s))
    got = voc_ap(torch.cat(scores), torch.cat(tps), sum(len(g) for g in gts))
    assert got == pytest.approx(_naive_voc(dets, gts, 0.5))


def test_a_second_detection_of_one_object_is_a_false_positive() -> None:
    """Both detections have their best IoU with object 0: the higher-scored one takes it."""
    ious = T([[0.6, 0.0], [0.9, 0.55]], dtype=torch.float64)
    assert voc_true_positives(T([0.5, 0.4], dtype=torch.float64), ious).tolist() == [True, False]


def test_region_iou_against_naive_masks() -> None:
    """Pixel IoU of each detection with each region, by one bincount, equals mask arithmetic."""
    rng = np.random.default_rng(9)
    labels = torch.from_numpy(rng.integers(0, 4, (9, 11)))
    regions = torch.from_numpy(rng.random((2, 9, 11)) < 0.4)
    got = region_iou_matrix(labels, 3, regions)
    for k in range(3):
        d = labels == k + 1
        for j in range(2):
            want = float((d & regions[j]).sum()) / float((d | regions[j]).sum())
            assert float(got[k, j]) == pytest.approx(want)


def test_box_iou_by_hand() -> None:
    """[0, 0, 4, 4] and [2, 0, 4, 4]: intersection 2 x 4 = 8, union 16 + 16 - 8 = 24 -> 1/3."""
    iou = box_iou_matrix(T([[0.0, 0, 4, 4]]), T([[2.0, 0, 4, 4], [10.0, 0, 1, 1]]))
    assert iou.tolist() == [[pytest.approx(1 / 3), 0.0]]


def test_no_objects_gives_nan_and_no_detections_zero() -> None:
    assert np.isnan(voc_ap(T([0.5]), T([False]), 0))
    assert voc_ap(torch.zeros(0), torch.zeros(0, dtype=torch.bool), 3) == 0.0


def test_thresholds_are_exact_on_float32_maps() -> None:
    """t = 0.1 is not a float32: a float32 score is >= 0.1 iff it is >= the next float32 above 0.1,
    so the comparison in float32 equals the one in float64."""
    lo32 = torch.tensor(0.1, dtype=torch.float32)  # rounds below 0.1
    below = float(lo32) < 0.1
    loc = torch.stack([lo32, torch.nextafter(lo32, torch.tensor(1.0)), torch.tensor(0.05)])
    got = ScoreRange.at_least(loc, 0.1)
    assert got.tolist() == (loc.double() >= 0.1).tolist() and got.tolist()[0] == (not below)
    bins = ScoreRange(0.0, 1.0).bins(torch.tensor([0.0, 0.4999, 0.5, 1.0, 2.0, -1.0]), 2)
    assert bins.tolist() == [0, 0, 1, 1, 1, 0]


# ------------------------------------------------------------------------------ the pass over the maps


def test_score_maps_is_each_accumulator_fed_alone(small_benchmark) -> None:
    """``score_maps`` (the engine's one pass) gives what a PixelHistogram and a FieldAccumulator fed
    the same maps one by one give, to the bit; a metric not asked for is None.

    By hand, the second case: with the field's metrics off and pixel metrics on, the field result is
    None and the pixel result equals the lone histogram's."""
    from dataclasses import asdict

    from lcdicd_zoo.data.format_v1 import load_benchmark
    from lcdicd_zoo.evaluation.inputs import benchmark_boxes
    from lcdicd_zoo.evaluation.metrics.field_metrics import FieldAccumulator, FieldSettings
    from lcdicd_zoo.evaluation.metrics.passes import score_maps
    from lcdicd_zoo.evaluation.metrics.pixel_metrics import PixelHistogram
    from lcdicd_zoo.evaluation.metrics.regions import query_truth, uses_segmentation

    bench = load_benchmark(small_benchmark)
    queries = sorted(im.id for im in bench.by_role("query"))
    gen = torch.Generator().manual_seed(0)
    maps = [(q, torch.rand(bench.image(q).height, bench.image(q).width, generator=gen)) for q in queries]
    lo, hi = min(float(m.min()) for _, m in maps), max(float(m.max()) for _, m in maps)
    boxes = benchmark_boxes(bench, queries)
    field = FieldSettings(num_bins=50)

    hist = PixelHistogram(lo, hi)
    acc = FieldAccumulator(field, lo, hi, regions=uses_segmentation(bench, queries))
    for q, m in maps:
        truth = query_truth(bench, q)
        hist.add(q, m, boxes[q], mask=truth.union)
        acc.add(m, truth)
    want_px, want_field = hist.result(), acc.result()

    got_px, got_field = score_maps(bench, queries, maps, lo, hi, boxes, pixel_metrics=True, field=field)
    assert asdict(got_px) == asdict(want_px)
    assert got_field.summary() == want_field.summary()

    off = FieldSettings(enabled=False)
    px_only = score_maps(bench, queries, maps, lo, hi, boxes, pixel_metrics=True, field=off)
    assert px_only[1] is None and asdict(px_only[0]) == asdict(want_px)
    field_only = score_maps(bench, queries, maps, lo, hi, boxes, pixel_metrics=False, field=field)
    assert field_only[0] is None and field_only[1].summary() == want_field.summary()
