"""Time the evaluation protocol itself, not the detectors (a script, outside the package).

Run from a checkout, with the package installed: ``python benchmarks/protocol_speed.py [--full]
[--queries N]``.

Cases: a default-like run (150 queries of 320x240, about 2.5 boxes each) and a paper-like run
(1,000 queries of 616x808; ``--full`` also 1,000 of 1232x1616). LoC maps are i.i.d. uniform float32
noise (all values distinct: the worst case for the sort), made one at a time as a detector would
deliver them; only the protocol's calls are timed, map generation is not. Memory stays bounded:
maps are pooled to cell grids as they arrive and dropped.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterator
from pathlib import Path

import torch

from lcdicd_zoo.evaluation.inputs import as_loc_map
from lcdicd_zoo.evaluation.metrics.lcd_metrics import lcd_metrics
from lcdicd_zoo.evaluation.metrics.pixel_metrics import PixelHistogram
from lcdicd_zoo.evaluation.protocol.sampling import CandidateSampler
from lcdicd_zoo.evaluation.protocol.topx import TopXAccumulator


def _boxes(gen: torch.Generator, height: int, width: int) -> torch.Tensor:
    n = int(torch.randint(1, 5, (1,), generator=gen))  # 1..4, mean 2.5
    wh = (torch.rand(n, 2, generator=gen) * 0.25 + 0.05) * torch.tensor([width, height], dtype=torch.float32)
    xy = torch.rand(n, 2, generator=gen) * (torch.tensor([width, height]) - wh)
    return torch.cat([xy, wh], 1).double()


def _queries(
    n: int, height: int, width: int, seed: int = 0
) -> Iterator[tuple[int, torch.Tensor, torch.Tensor]]:
    gen = torch.Generator().manual_seed(seed)
    for qid in range(n):
        yield qid, torch.rand(height, width, generator=gen), _boxes(gen, height, width)


def _timed(fn, *args, **kwargs) -> tuple[object, float]:
    t = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t


def bench_case(n: int, height: int, width: int, *, iou: bool = True) -> dict[str, float]:
    """Protocol seconds for one case: top-X (coverage, optionally iou) and pixel AUROC / AP."""
    acc_cov, acc_iou = TopXAccumulator(mode="coverage"), TopXAccumulator(mode="iou")
    t_add = t_add_iou = t_range = t_hist = 0.0
    lo, hi = float("inf"), float("-inf")
    for qid, loc, boxes in _queries(n, height, width):
        loc, dt = _timed(as_loc_map, qid, loc, (height, width))  # once, as the engine does
        t_add += dt + _timed(acc_cov.add, qid, loc, boxes)[1]
        if iou:
            t_add_iou += _timed(acc_iou.add, qid, loc, boxes)[1]
        (a, b), dt = _timed(torch.aminmax, loc)  # pixel metrics, first (label-free) pass
        lo, hi, t_range = min(lo, float(a)), max(hi, float(b)), t_range + dt
    res, t_cov = _timed(acc_cov.result)
    out = {"topx_coverage_s": t_add + t_cov, "topx_add_s": t_add, "topx_rank_score_s": t_cov}
    if iou:
        _, t_iou = _timed(acc_iou.result)
        out["topx_iou_s"] = t_add_iou + t_iou
    hist = PixelHistogram(lo, hi)
    for qid, loc, boxes in _queries(n, height, width):  # second pass: the same maps again
        t_hist += _timed(hist.add, qid, loc, boxes)[1]  # the engine's second pass: maps already checked
    _, dt = _timed(hist.result)
    out["pixel_metrics_s"] = t_range + t_hist + dt
    out["total_cells"] = res.total_cells
    out["n_objects"] = res.n_objects
    return out


def bench_db_and_lcd(n_queries: int = 1000, n_map: int = 3000) -> dict[str, float]:
    """Database sampling (N = 100) and LCD metrics for ``n_queries`` queries over ``n_map`` map images."""
    from lcdicd_zoo.data.format_v1 import ImageRecord, Pair, make_benchmark

    images = [ImageRecord(i, f"m/{i}.png", 808, 616, "SU", i // 3, "map") for i in range(n_map)]
    images += [
        ImageRecord(10**6 + q, f"q/{q}.png", 808, 616, "WI", q % (n_map // 3), "query")
        for q in range(n_queries)
    ]
    pairs = [Pair(10**6 + q, 3 * (q % (n_map // 3))) for q in range(n_queries)]
    bench = make_benchmark(Path("."), {"name": "bench"}, images, [], [], pairs)
    t = time.perf_counter()
    sampler = CandidateSampler(bench, n=100, seed=0)
    dbs = {q.id: sampler(q.id) for q in bench.by_role("query")}
    t_db = time.perf_counter() - t
    gen = torch.Generator().manual_seed(0)
    hyps = {q: [db[int(i)] for i in torch.randperm(100, generator=gen)[:10]] for q, db in dbs.items()}
    refs = {p.query_id: p.reference_id for p in pairs}
    _, t_lcd = _timed(lcd_metrics, hyps, refs)
    return {"database_s": t_db, "lcd_metrics_s": t_lcd}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=1000, help="queries in the paper-like cases")
    parser.add_argument("--full", action="store_true", help="also run 1232x1616 (full NCLT size)")
    parser.add_argument("--threads", type=int, default=None, help="torch threads (default: torch's)")
    args = parser.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads")
    cases = [("default-like", 150, 240, 320), ("paper-like", args.queries, 616, 808)]
    if args.full:
        cases.append(("paper-full", args.queries, 1232, 1616))
    for name, n, h, w in cases:
        r = bench_case(n, h, w)
        print(
            f"{name:13s} {n:5d} q x {h}x{w} ({r['total_cells']} cells, {r['n_objects']} objects): "
            f"top-X coverage {r['topx_coverage_s']:.2f} s (pool+check {r['topx_add_s']:.2f}, "
            f"rank+score {r['topx_rank_score_s']:.2f}), iou {r['topx_iou_s']:.2f} s, "
            f"pixel AUROC/AP {r['pixel_metrics_s']:.2f} s"
        )
    r = bench_db_and_lcd(args.queries)
    print(
        f"databases N=100 for {args.queries} q over 3000 map images {r['database_s']:.2f} s, "
        f"LCD metrics {r['lcd_metrics_s']:.3f} s"
    )


if __name__ == "__main__":
    main()
