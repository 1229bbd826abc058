"""Exactness tests of the top-X,Y protocol: cells, the global cut, coverage, IoU, sanity methods.

Hand-worked cases spell out their numbers in the docstrings; naive loop references live only here.
"""

from __future__ import annotations

import math

import pytest
import torch

from lcdicd_zoo.evaluation import (
    ProtocolInputError,
    box_coverage,
    box_iou,
    box_mask,
    box_pixel_ranges,
    cell_scores,
    cells_to_pixels,
    evaluate_topx,
    num_selected,
    rank_cells,
    select_top_cells,
)

# ------------------------------------------------------------------------------------------ helpers


def map_from_cells(cells: list[list[float]], height: int, width: int, cell_px: int = 10) -> torch.Tensor:
    """A pixel map whose cell maxima are ``cells``: 0 everywhere except one pixel per cell holding the
    cell's value, at the cell's last existing pixel (so pooling must find it, not read a corner)."""
    loc = torch.zeros(height, width, dtype=torch.float64)
    for r, row in enumerate(cells):
        for q, v in enumerate(row):
            loc[min((r + 1) * cell_px, height) - 1, min((q + 1) * cell_px, width) - 1] = v
    return loc


def naive_cell_scores(loc: torch.Tensor, cell_px: int) -> torch.Tensor:
    H, W = loc.shape
    h, w = math.ceil(H / cell_px), math.ceil(W / cell_px)
    out = torch.empty(h, w, dtype=loc.dtype)
    for r in range(h):
        for q in range(w):
            best = -math.inf
            for v in range(r * cell_px, min((r + 1) * cell_px, H)):
                for u in range(q * cell_px, min((q + 1) * cell_px, W)):
                    best = max(best, float(loc[v, u]))
            out[r, q] = best
    return out


def naive_box_pixels(box: list[float], H: int, W: int) -> set[tuple[int, int]]:
    """Pixels (v, u) of a box: centre in [x, x+w) x [y, y+h); an empty axis takes the centre's pixel."""
    x, y, w, h = box
    cols = [u for u in range(W) if x <= u + 0.5 < x + w]
    rows = [v for v in range(H) if y <= v + 0.5 < y + h]
    if not cols:
        cols = [min(max(math.floor(x + w / 2), 0), W - 1)]
    if not rows:
        rows = [min(max(math.floor(y + h / 2), 0), H - 1)]
    return {(v, u) for v in rows for u in cols}


def naive_coverage(sel: torch.Tensor, box: list[float], cell_px: int, H: int, W: int) -> float:
    pixels = naive_box_pixels(box, H, W)
    hit = sum(bool(sel[v // cell_px, u // cell_px]) for v, u in pixels)
    return hit / len(pixels)


def naive_iou(sel: torch.Tensor, box: list[float], cell_px: int, H: int, W: int, connectivity: int) -> float:
    h, w = sel.shape
    label = [[0] * w for _ in range(h)]
    steps = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if connectivity == 8:
        steps += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    n = 0
    for r in range(h):
        for q in range(w):
            if sel[r, q] and not label[r][q]:
                n += 1
                stack = [(r, q)]
                label[r][q] = n
                while stack:
                    a, b = stack.pop()
                    for da, db in steps:
                        c, d = a + da, b + db
                        if 0 <= c < h and 0 <= d < w and sel[c, d] and not label[c][d]:
                            label[c][d] = n
                            stack.append((c, d))
    pixels = naive_box_pixels(box, H, W)
    touching = {label[v // cell_px][u // cell_px] for v, u in pixels} - {0}
    union = {(v, u) for v in range(H) for u in range(W) if label[v // cell_px][u // cell_px] in touching}
    return len(pixels & union) / len(pixels | union)


def random_box(gen: torch.Generator, H: int, W: int) -> list[float]:
    """A random box overlapping the image: sometimes thinner than a pixel, sometimes sticking out."""
    w = float(torch.rand(1, generator=gen)) * (W * 0.6) + (0.3 if torch.rand(1, generator=gen) < 0.2 else 1.0)
    h = float(torch.rand(1, generator=gen)) * (H * 0.6) + (0.3 if torch.rand(1, generator=gen) < 0.2 else 1.0)
    x = float(torch.rand(1, generator=gen)) * (W + 2) - 2 - w / 3
    y = float(torch.rand(1, generator=gen)) * (H + 2) - 2 - h / 3
    x, y = min(max(x, -w + 0.6), W - 0.6), min(max(y, -h + 0.6), H - 0.6)
    return [x, y, w, h]


# ------------------------------------------------------------------------------------- hand cases


def hand_case() -> tuple[dict, dict]:
    """Two 20x30 (H x W) queries, cell_px = 10, so 2x3 cells each and T = 12 cells.

    Cell LoC (row-major), query 1: [[0.9, 0.1, 0.3], [0.2, 0.8, 0.4]];
    query 2: [[0.7, 0.05, 0.6], [0.5, 0.15, 0.35]].
    """
    q1 = map_from_cells([[0.9, 0.1, 0.3], [0.2, 0.8, 0.4]], 20, 30)
    q2 = map_from_cells([[0.7, 0.05, 0.6], [0.5, 0.15, 0.35]], 20, 30)
    boxes = {
        1: torch.tensor([[0.0, 0.0, 20.0, 10.0], [15.0, 5.0, 10.0, 10.0]]),
        2: torch.tensor([[20.6, 3.7, 8.3, 12.2]]),
    }
    return {1: q1, 2: q2}, boxes


def test_hand_worked_two_images_three_objects() -> None:
    """Worked on paper, fractions X = 5, 20, 50 %:

    K = floor(X/100 * 12 + 1/2): K(5) = floor(1.1) = 1, K(20) = floor(2.9) = 2, K(50) = 6.
    Global order (all values distinct): 0.9 q1(0,0), 0.8 q1(1,1), 0.7 q2(0,0), 0.6 q2(0,2),
    0.5 q2(1,0), 0.4 q1(1,2), 0.35, 0.3, ...
    Selected: X=5 {q1(0,0)}; X=20 {q1(0,0), q1(1,1)}; X=50 adds q2(0,0), q2(0,2), q2(1,0), q1(1,2).

    Objects (pixel centre in [x, x+w) x [y, y+h)):
    - A = q1 [0, 0, 20, 10]: cols 0..19, rows 0..9 = 200 px in cells (0,0), (0,1).
      coverage 100/200 = 0.5 at every X (cell (0,1) is never selected).
    - B = q1 [15, 5, 10, 10]: cols 15..24, rows 5..14 = 100 px, 25 px in each of (0,1), (0,2),
      (1,1), (1,2). coverage: X=5 0; X=20 25/100 = 0.25; X=50 50/100 = 0.5.
    - C = q2 [20.6, 3.7, 8.3, 12.2]: cols ceil(20.1)=21 .. ceil(28.4)-1=28 (8), rows ceil(3.2)=4 ..
      ceil(15.4)-1=15 (12) = 96 px: 48 in (0,2), 48 in (1,2). coverage X=5,20: 0; X=50: 0.5.
    Accuracy [%], θ = 0.5 / 0.25: X=5: A / A = 33.3 / 33.3; X=20: A / A,B = 33.3 / 66.7; X=50: 100 / 100.
    """
    maps, boxes = hand_case()
    res = evaluate_topx(maps, boxes, fractions=(5, 20, 50), thresholds=(0.5, 0.25), seed=123)
    assert res.mode == "coverage" and res.total_cells == 12
    assert res.k_cells == {5: 1, 20: 2, 50: 6}
    assert res.box_px.tolist() == [200, 100, 96]
    expected_cov = [[0.5, 0.5, 0.5], [0.0, 0.25, 0.5], [0.0, 0.0, 0.5]]
    assert res.coverage.tolist() == expected_cov
    third, two_thirds = 100 / 3, 200 / 3
    assert res.accuracy[5] == pytest.approx({0.5: third, 0.25: third})
    assert res.accuracy[20] == pytest.approx({0.5: third, 0.25: two_thirds})
    assert res.accuracy[50] == pytest.approx({0.5: 100.0, 0.25: 100.0})
    sel = select_top_cells([cell_scores(maps[1]), cell_scores(maps[2])], (5, 20, 50), seed=7)
    assert sel[5][0].nonzero().tolist() == [[0, 0]] and not sel[5][1].any()
    assert sel[20][0].nonzero().tolist() == [[0, 0], [1, 1]] and not sel[20][1].any()
    assert sel[50][0].nonzero().tolist() == [[0, 0], [1, 1], [1, 2]]
    assert sel[50][1].nonzero().tolist() == [[0, 0], [0, 2], [1, 0]]
    rows = res.rows()
    assert len(rows) == 3 * 3
    row = next(r for r in rows if r["query_id"] == 1 and r["object_index"] == 1 and r["top_x"] == 20)
    assert row["coverage"] == 0.25 and row["detected@0.25"] and not row["detected@0.5"]
    assert res.query_id.tolist() == [1, 1, 2] and res.iou is None


def test_k_definition_round_half_up() -> None:
    """K = floor(X/100 * T + 1/2): 5 % of 10 = 0.5 -> 1; 12.5 % of 4 = 0.5 -> 1; 15 % of 10 = 1.5 -> 2;
    4 % of 10 = 0.4 -> 0; 100 % -> T; 0 % -> 0."""
    assert num_selected(10, 5) == 1
    assert num_selected(4, 12.5) == 1
    assert num_selected(10, 15) == 2
    assert num_selected(10, 4) == 0
    assert num_selected(37, 100) == 37 and num_selected(37, 0) == 0
    with pytest.raises(ValueError):
        num_selected(10, 101)


def test_partial_edge_cells() -> None:
    """A 17x25 (H x W) map with cell_px = 10 has 2x3 cells; the last row holds 7 pixel rows, the last
    column 5 pixel columns. The map is 0 except pixel (16, 24) = 5 (the bottom-right partial cell)
    and pixel (3, 22) = 2 (top-right partial column).

    Cells: [[0, 0, 2], [0, 0, 5]]. With X = 100/6 % (K = 1), only cell (1, 2) is selected: it holds
    rows 10..16 x cols 20..24 = 35 pixels. Box [20, 10, 5, 7] is exactly that cell: coverage 1.
    Box [15, 10, 10, 7] (cols 15..24, rows 10..16 = 70 px) is half in it: coverage 35/70 = 0.5.
    """
    loc = torch.zeros(17, 25)
    loc[16, 24], loc[3, 22] = 5.0, 2.0
    cells = cell_scores(loc, 10)
    assert cells.tolist() == [[0, 0, 2], [0, 0, 5]]
    assert cell_scores(torch.arange(35.0).reshape(5, 7), 10).tolist() == [[34.0]]  # smaller than one cell
    sel = select_top_cells([cells], (100 / 6,))[100 / 6][0]
    assert sel.tolist() == [[False, False, False], [False, False, True]]
    px = cells_to_pixels(sel, 10, 17, 25)
    assert px.shape == (17, 25) and int(px.sum()) == 35
    cov = box_coverage(sel, torch.tensor([[20.0, 10.0, 5.0, 7.0], [15.0, 10.0, 10.0, 7.0]]), 10, 17, 25)
    assert cov.tolist() == [1.0, 0.5]
    res = evaluate_topx({9: loc}, {9: torch.tensor([[15.0, 10.0, 10.0, 7.0]])}, fractions=(100 / 6,))
    assert res.total_cells == 6 and res.coverage.tolist() == [[0.5]]


def test_box_pixel_membership_rule() -> None:
    """Centres in [x, x+w): [2, 3, 10, 8] -> cols 2..11, rows 3..10 (80 px); [2.5, 0, 1, 1] -> col 2
    (centre 2.5 is in [2.5, 3.5)); [2.6, 1.2, 0.8, 0.2] holds no centre -> the pixel of its centre
    (3.0, 1.3) = col 3, row 1; [-3, -3, 4, 4] is clipped to cols/rows 0..0."""
    r = box_pixel_ranges(
        torch.tensor(
            [[2, 3, 10, 8], [2.5, 0, 1, 1], [2.6, 1.2, 0.8, 0.2], [-3, -3, 4, 4]], dtype=torch.float64
        ),
        20,
        30,
    )
    assert r.tolist() == [[2, 3, 12, 11], [2, 0, 3, 1], [3, 1, 4, 2], [0, 0, 1, 1]]
    m = box_mask(torch.tensor([[2.0, 3.0, 10.0, 8.0], [5.0, 5.0, 10.0, 10.0]]), 20, 30)
    # [5, 5, 10, 10] holds cols/rows 5..14 (100 px); the overlap is cols 5..11 x rows 5..10 = 42 px.
    assert int(m.sum()) == 80 + 100 - 42


def test_ties_at_the_cut_seeded() -> None:
    """10x10 cells (100x100 px): 10 cells of LoC 2, 20 of LoC 1, 70 of LoC 0. X = 20 -> K = 20:
    every LoC-2 cell, exactly 10 of the 20 tied LoC-1 cells, no LoC-0 cell. The tied 10 are chosen
    by the seed: the same seed twice gives the same cells, different seeds differ."""
    cells = torch.zeros(100)
    cells[torch.randperm(100, generator=torch.Generator().manual_seed(0))[:30]] = 1.0
    twos = (cells == 1).nonzero().squeeze(1)[:10]
    cells[twos] = 2.0
    cells = cells.reshape(10, 10)
    picks = []
    for seed in range(5):
        sel = select_top_cells([cells], (10, 20), seed=seed)
        s20 = sel[20][0]
        assert int(s20.sum()) == 20
        assert bool(s20[cells == 2].all()) and int(s20[cells == 1].sum()) == 10 and not s20[cells == 0].any()
        assert bool((sel[10][0] <= s20).all())  # one order: X=10 is a prefix of X=20
        assert int(sel[10][0].sum()) == 10 and bool(sel[10][0][cells == 2].all())
        again = select_top_cells([cells], (10, 20), seed=seed)[20][0]
        assert torch.equal(s20, again)
        picks.append(tuple(s20.flatten().tolist()))
    assert len(set(picks)) > 1


def test_constant_maps_select_exact_counts() -> None:
    """Three constant maps (every cell tied): K(15) = floor(0.15 * 3 * 12 + 1/2) = floor(5.9) = 5
    cells in all, spread by the seed, never all in one map by construction of the order."""
    maps = [torch.full((3, 4), 0.5) for _ in range(3)]
    sel = select_top_cells(maps, (15,), seed=3)[15]
    assert sum(int(s.sum()) for s in sel) == 5


def test_iou_vs_coverage() -> None:
    """A 40x40 query, cell_px = 10 (4x4 cells, T = 16). LoC 1 on cells (0,0), (0,1), (0,2) (an edge-
    connected strip), (1,3) (diagonal neighbour of (0,2)) and (3,0) (isolated); 0 elsewhere.
    X = 31.25 % -> K = 5: exactly those five cells are selected.

    Box A = [0, 0, 10, 10] is cell (0,0) (100 px): coverage 1.0.
    IoU, 4-connectivity: U = strip of 3 cells = 300 px -> IoU = 100 / 300 = 1/3.
    IoU, 8-connectivity: (1,3) joins -> U = 400 px -> IoU = 0.25. (3,0) never touches A.
    Box B = [30, 30, 10, 10] is unselected cell (3,3): coverage 0, IoU 0.
    θ = 0.5: coverage detects A, iou does not; θ = 0.3: iou-4 detects A, iou-8 does not.
    """
    cells = torch.zeros(4, 4)
    for r, q in [(0, 0), (0, 1), (0, 2), (1, 3), (3, 0)]:
        cells[r, q] = 1.0
    loc = cells.repeat_interleave(10, 0).repeat_interleave(10, 1)
    boxes = {1: torch.tensor([[0.0, 0.0, 10.0, 10.0], [30.0, 30.0, 10.0, 10.0]])}
    kw = dict(fractions=(31.25,), thresholds=(0.5, 0.3))
    cov = evaluate_topx({1: loc}, boxes, mode="coverage", **kw)
    iou4 = evaluate_topx({1: loc}, boxes, mode="iou", connectivity=4, **kw)
    iou8 = evaluate_topx({1: loc}, boxes, mode="iou", connectivity=8, **kw)
    assert cov.k_cells == {31.25: 5}
    assert cov.coverage[:, 0].tolist() == [1.0, 0.0]
    assert iou4.iou[:, 0].tolist() == pytest.approx([1 / 3, 0.0])
    assert iou8.iou[:, 0].tolist() == pytest.approx([0.25, 0.0])
    assert cov.accuracy[31.25] == {0.5: 50.0, 0.3: 50.0}
    assert iou4.accuracy[31.25] == {0.5: 0.0, 0.3: 50.0}
    assert iou8.accuracy[31.25] == {0.5: 0.0, 0.3: 0.0}
    assert iou4.mode == "iou" and iou4.connectivity == 4 and cov.connectivity is None
    assert iou4.coverage.tolist() == cov.coverage.tolist()  # coverage is reported in both modes


# ------------------------------------------------------------------------------ sanity methods


def cell_aligned_benchmark(n_images: int = 100, seed: int = 0) -> tuple[dict, dict]:
    """n_images 40x40 queries (16 cells each) with 3 boxes on 3 distinct whole cells: detection of
    such a box at any θ <= 1 is exactly "its cell is selected"."""
    gen = torch.Generator().manual_seed(seed)
    boxes = {}
    for i in range(n_images):
        cells = torch.randperm(16, generator=gen)[:3]
        ten = torch.full((3,), 10.0)
        boxes[i] = torch.stack([(cells % 4) * 10.0, (cells // 4) * 10.0, ten, ten], 1)
    return {i: torch.zeros(40, 40) for i in range(n_images)}, boxes


def test_oracle_scores_100() -> None:
    """Oracle LoC = 1 inside boxes (the protocol's pixel rule), 0 elsewhere, on 8 random 120x160
    queries with 1-3 boxes of at most 20x20 px. Let n1 = cells with LoC 1; at every X with K(X) >= n1
    all box pixels are selected, so coverage = 1 and accuracy = 100 % at both θ. (X = 20 gives
    K = floor(0.2 * 8 * 192 + 1/2) = 307 cells; n1 <= 8 * 3 * 9 = 216 since a box <= 20 px spans
    at most 3x3 cells.)"""
    gen = torch.Generator().manual_seed(1)
    maps, boxes = {}, {}
    for q in range(8):
        n = int(torch.randint(1, 4, (1,), generator=gen))
        wh = torch.rand(n, 2, generator=gen) * 18 + 2
        xy = torch.rand(n, 2, generator=gen) * torch.tensor([160.0 - 20, 120.0 - 20])
        boxes[q] = torch.cat([xy, wh], 1)
        maps[q] = box_mask(boxes[q], 120, 160).float()
    n1 = sum(int((cell_scores(m) > 0).sum()) for m in maps.values())
    res = evaluate_topx(maps, boxes, fractions=(5, 10, 15, 20))
    big = [x for x, k in res.k_cells.items() if k >= n1]
    assert 20 in big, (n1, res.k_cells)
    for x in big:
        assert res.accuracy[x] == {0.5: 100.0, 0.25: 100.0}


def test_random_within_binomial_and_constant_like_random() -> None:
    """300 single-cell boxes over 1,600 cells (18.75 % of them, so the oracle fits into X = 20).
    With K cells selected uniformly at random, each box is detected with probability p = K / T; the
    count is hypergeometric-like with sd <= sqrt(n p (1-p)). X = 20: p = 320/1600 = 0.2, n = 300 ->
    mean 60 objects (20 %), sd <= 6.93 objects (2.31 %); assert within 4 sd at every X and θ.
    i.i.d. noise and a constant map (all ties, broken by the seed) both land there, far below the
    oracle's 100 %."""
    maps, boxes = cell_aligned_benchmark()
    gen = torch.Generator().manual_seed(5)
    noise = {q: torch.rand(40, 40, generator=gen) for q in maps}
    constant = {q: torch.full((40, 40), 0.5) for q in maps}
    oracle = {q: box_mask(boxes[q], 40, 40).float() for q in maps}
    fractions = (5, 10, 20)
    r_noise = evaluate_topx(noise, boxes, fractions=fractions, seed=0)
    r_const = evaluate_topx(constant, boxes, fractions=fractions, seed=0)
    r_oracle = evaluate_topx(oracle, boxes, fractions=fractions)
    n = 300
    for x in fractions:
        p = r_noise.k_cells[x] / r_noise.total_cells
        sd = 100 * math.sqrt(p * (1 - p) / n)
        for res in (r_noise, r_const):
            for t in (0.5, 0.25):
                assert abs(res.accuracy[x][t] - 100 * p) <= 4 * sd, (x, t, res.accuracy[x][t], 100 * p)
    assert r_oracle.accuracy[20] == {0.5: 100.0, 0.25: 100.0}
    assert r_const.accuracy[20][0.25] < 20 + 4 * 2.31 < 50


def test_constant_map_is_not_an_oracle_even_when_boxes_sit_first_in_order() -> None:
    """Boxes on 3 cells of each of queries 0..19 only: these are the first 20 % of cells in the
    concatenation order (100 queries x 16 cells, T = 1,600, K(20) = 320 = queries 0..19). A tie-break
    by position would make a constant map score 100 %; the seeded random order gives about 20 %
    (n = 60 objects, p = 0.2, sd <= 5.2 %): assert below 20 + 4 sd = 40.7 %."""
    maps, boxes = cell_aligned_benchmark()
    boxes = {q: b if q < 20 else torch.zeros(0, 4) for q, b in boxes.items()}
    constant = {q: torch.full((40, 40), 0.5) for q in maps}
    for seed in range(3):
        res = evaluate_topx(constant, boxes, fractions=(20,), seed=seed)
        assert res.n_objects == 60 and res.k_cells[20] == 320
        assert res.accuracy[20][0.5] < 40.7


# ------------------------------------------------------------------------- naive references


@pytest.mark.parametrize("seed", range(4))
def test_vectorised_equals_naive(seed: int) -> None:
    """Cell pooling, top-K selection (distinct values), coverage and IoU (4 and 8) of the vectorised
    code equal Python loops over cells and pixels on random maps, cell sizes and boxes."""
    gen = torch.Generator().manual_seed(100 + seed)
    for _ in range(6):
        H, W = (int(v) for v in torch.randint(1, 36, (2,), generator=gen))
        cell_px = [1, 3, 7, 10][int(torch.randint(0, 4, (1,), generator=gen))]
        loc = torch.rand(H, W, generator=gen, dtype=torch.float64)
        cells = cell_scores(loc, cell_px)
        assert torch.equal(cells, naive_cell_scores(loc, cell_px))
        frac = float(torch.rand(1, generator=gen)) * 60
        sel = select_top_cells([cells], (frac,), seed=seed)[frac][0]
        k = num_selected(cells.numel(), frac)
        top = sorted(range(cells.numel()), key=lambda i: -float(cells.flatten()[i]))[:k]
        assert sorted(sel.flatten().nonzero().squeeze(1).tolist()) == sorted(top)
        boxes = [random_box(gen, H, W) for _ in range(3)]
        bt = torch.tensor(boxes, dtype=torch.float64)
        cov = box_coverage(sel, bt, cell_px, H, W)
        assert cov.tolist() == pytest.approx(
            [naive_coverage(sel, b, cell_px, H, W) for b in boxes], abs=1e-12
        )
        for conn in (4, 8):
            iou = box_iou(sel, bt, cell_px, H, W, connectivity=conn)
            ref = [naive_iou(sel, b, cell_px, H, W, conn) for b in boxes]
            assert iou.tolist() == pytest.approx(ref, abs=1e-12)


def test_batched_selection_matches_single() -> None:
    """box_coverage on a (n_X, h, w) stack equals one call per selection."""
    gen = torch.Generator().manual_seed(9)
    sel = torch.rand(4, 3, 5, generator=gen) > 0.5
    boxes = torch.tensor([[1.0, 2.0, 30.0, 11.0], [40.2, 0.0, 3.3, 24.0]])
    stacked = box_coverage(sel, boxes, 10, 24, 47)
    for i in range(4):
        assert torch.equal(stacked[i], box_coverage(sel[i], boxes, 10, 24, 47))


def test_input_order_and_mixed_dtypes_do_not_matter() -> None:
    """Queries are ranked in id order whatever the mapping order, and float32/float64 maps mix."""
    maps, boxes = hand_case()
    gen = torch.Generator().manual_seed(2)
    maps = {q: torch.round(torch.rand(20, 30, generator=gen) * 4) / 4 for q in (5, 3, 8)}  # many ties
    boxes = {q: torch.tensor([[2.0, 2.0, 15.0, 12.0]]) for q in maps}
    a = evaluate_topx(maps, boxes, seed=4)
    b = evaluate_topx(dict(reversed(list(maps.items()))), dict(reversed(list(boxes.items()))), seed=4)
    assert torch.equal(a.coverage, b.coverage)
    maps64 = {q: m.double() if q == 3 else m for q, m in maps.items()}
    assert torch.equal(evaluate_topx(maps64, boxes, seed=4).coverage, a.coverage)


def test_batched_scoring_equals_per_query(monkeypatch: pytest.MonkeyPatch) -> None:
    """Queries of mixed sizes scored in tiny batches (one query per batch) give the same per-object
    coverage and IoU as the default large batches, and both equal the per-query box functions."""
    import lcdicd_zoo.evaluation.protocol.topx as topx

    gen = torch.Generator().manual_seed(11)
    sizes = [(20, 30), (17, 25), (20, 30), (33, 8), (17, 25)]
    maps = {q: torch.rand(*hw, generator=gen) for q, hw in enumerate(sizes)}
    boxes = {
        q: torch.tensor([random_box(gen, *hw) for _ in range(q % 3 + 1)], dtype=torch.float64)
        for q, hw in enumerate(sizes)
    }
    big = evaluate_topx(maps, boxes, mode="iou", fractions=(10, 30), seed=2)
    monkeypatch.setattr(topx, "_BATCH_ELEMENTS", 1)
    small = evaluate_topx(maps, boxes, mode="iou", fractions=(10, 30), seed=2)
    assert torch.equal(big.coverage, small.coverage) and torch.equal(big.iou, small.iou)
    sel = select_top_cells([cell_scores(maps[q]) for q in range(5)], (10, 30), seed=2)
    rows = 0
    for q, (H, W) in enumerate(sizes):
        n = boxes[q].shape[0]
        for a, x in enumerate((10, 30)):
            assert (
                big.coverage[rows : rows + n, a].tolist()
                == box_coverage(sel[x][q], boxes[q], 10, H, W).tolist()
            )
            assert big.iou[rows : rows + n, a].tolist() == box_iou(sel[x][q], boxes[q], 10, H, W).tolist()
        rows += n


def test_rank_cells_prefix_property() -> None:
    """Selections for growing X are nested and their sizes are exactly K(X)."""
    gen = torch.Generator().manual_seed(3)
    maps = [torch.randint(0, 3, (4, 6), generator=gen).float() for _ in range(5)]
    ranking = rank_cells(maps, (5, 10, 15, 20, 60), seed=1)
    prev = None
    for i, x in enumerate(ranking.k):
        count = sum(int(ranking.selected(j)[i].sum()) for j in range(5))
        assert count == ranking.k[x] == num_selected(120, x)
        cur = torch.cat([ranking.selected(j)[i].flatten() for j in range(5)])
        if prev is not None:
            assert bool((prev <= cur).all())
        prev = cur


# ----------------------------------------------------------------------------------- bad input


def test_bad_inputs_name_the_query() -> None:
    """Wrong shape (given sizes), NaN, +inf, -inf, wrong box shape, key mismatch and empty sets."""
    ok = torch.zeros(20, 30)
    box = {7: torch.tensor([[0.0, 0.0, 5.0, 5.0]])}
    with pytest.raises(ProtocolInputError, match=r"query 7: LoC map has shape \(30, 20\)"):
        evaluate_topx({7: ok.T}, box, sizes={7: (20, 30)})
    for bad, word in [(float("nan"), "1 NaN"), (float("inf"), "1 inf"), (-float("inf"), "1 inf")]:
        m = ok.clone()
        m[3, 4] = bad
        with pytest.raises(ValueError, match=f"query 7: .*{word}"):
            evaluate_topx({7: m}, box)
    with pytest.raises(ProtocolInputError, match="query 7: LoC map must be 2-D"):
        evaluate_topx({7: ok[None]}, box)
    with pytest.raises(ProtocolInputError, match="empty"):
        evaluate_topx({}, {})
    with pytest.raises(ProtocolInputError, match="same queries"):
        evaluate_topx({7: ok, 8: ok}, box)
    with pytest.raises(ProtocolInputError, match="query 7: boxes must have shape"):
        evaluate_topx({7: ok}, {7: torch.zeros(2, 3)})
    with pytest.raises(ProtocolInputError, match="query 7: box 0 .* does not overlap"):
        evaluate_topx({7: ok}, {7: torch.tensor([[40.0, 0.0, 5.0, 5.0]])})
    with pytest.raises(ProtocolInputError, match="no annotated objects"):
        evaluate_topx({7: ok}, {7: torch.zeros(0, 4)})
    with pytest.raises(ProtocolInputError, match="unknown protocol mode"):
        evaluate_topx({7: ok}, box, mode="area")
    with pytest.raises(ProtocolInputError, match="fractions"):
        evaluate_topx({7: ok}, box, fractions=(5, 5))
