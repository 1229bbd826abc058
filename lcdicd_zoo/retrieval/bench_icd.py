"""Per-query cost of ICD on top of LCD (DESIGN §6), on synthetic random features.

    python -m lcdicd_zoo.retrieval.bench_icd [--dims 1024 4096] [--sizes 100 1000 10000] [--device cpu]

(a) LCD only: one distance matrix (``--distance exact``: torch.cdist; ``mm``: one matmul) + NBNN +
top-Y; (b) ICD on top, reusing (a)'s distances: part ranks, box-space fusion of the Y hypotheses at the
query size, min pooling. Times are medians over queries (after 2 warm-up queries); feature extraction
is not included.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from collections.abc import Callable

import torch

from lcdicd_zoo.fusion.pooling import MinPooling
from lcdicd_zoo.fusion.rank_fusion import HarmonicFusion
from lcdicd_zoo.proposals.grid import Grid5Proposals
from lcdicd_zoo.retrieval.nbnn import DISTANCE_METHODS, nbnn_scores, part_distances, top_hypotheses
from lcdicd_zoo.retrieval.ranks import RANK_METHODS, part_ranks


def _timed(fn: Callable[[], object], sync: Callable[[], None]) -> tuple[object, float]:
    sync()
    t0 = time.perf_counter()
    out = fn()
    sync()
    return out, time.perf_counter() - t0


def bench_one(
    dim: int,
    size: int,
    *,
    parts: int,
    hypotheses: int,
    width: int,
    height: int,
    repeats: int,
    rank_method: str,
    distance: str,
    device: torch.device,
    seed: int,
) -> dict[str, float]:
    """Median per-query seconds of the LCD and ICD stages for one (D, M)."""
    g = torch.Generator(device="cpu").manual_seed(seed)
    db = torch.randn(size, parts, dim, generator=g).to(device)
    # squared norms once per map, as FeatureDatabase caches them
    norms = db.square().sum(dim=2) if distance == "mm" else None
    queries = torch.randn(repeats + 2, parts, dim, generator=g).to(device)  # 2 warm-up queries
    boxes = Grid5Proposals()(width, height)
    if parts != len(boxes):  # other part counts: repeat the grid (only the cost matters here)
        boxes = boxes.repeat((parts + len(boxes) - 1) // len(boxes), 1)[:parts]
    fusion, pooling = HarmonicFusion(), MinPooling()
    sync = torch.cuda.synchronize if device.type == "cuda" else (lambda: None)
    lcd_t, rank_t, fuse_t = [], [], []
    for i, q in enumerate(queries):

        def lcd(q: torch.Tensor = q) -> tuple[torch.Tensor, torch.Tensor]:
            dist = part_distances(q, db, method=distance, db_sq_norms=norms)
            rows, _ = top_hypotheses(nbnn_scores(dist), hypotheses)
            return dist, rows

        (dist, rows), t_lcd = _timed(lcd, sync)
        ranks, t_rank = _timed(lambda dist=dist, rows=rows: part_ranks(dist, rows, method=rank_method), sync)
        _, t_fuse = _timed(
            lambda ranks=ranks: pooling(fusion(boxes, ranks, height, width, worst_rank=size * parts)), sync
        )
        if i >= 2:
            lcd_t.append(t_lcd)
            rank_t.append(t_rank)
            fuse_t.append(t_fuse)
    lcd_s, rank_s, fuse_s = (statistics.median(t) for t in (lcd_t, rank_t, fuse_t))
    icd_s = statistics.median(r + f for r, f in zip(rank_t, fuse_t, strict=True))
    return {"lcd": lcd_s, "ranks": rank_s, "fusion": fuse_s, "icd": icd_s}


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dims", type=int, nargs="+", default=[1024, 4096], help="feature dimensions D")
    p.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000], help="database sizes M")
    p.add_argument("--parts", type=int, default=6, help="parts per image n (grid5 = 6)")
    p.add_argument("--hypotheses", type=int, default=10, help="Y")
    p.add_argument("--width", type=int, default=320, help="query width (LoC map size)")
    p.add_argument("--height", type=int, default=240, help="query height")
    p.add_argument("--repeats", type=int, default=0, help="timed queries per cell (0 = 30 / 10 / 5 by M)")
    p.add_argument("--rank-method", choices=RANK_METHODS, default="count")
    p.add_argument("--distance", choices=DISTANCE_METHODS, default="exact", help="exact cdist or matmul")
    p.add_argument("--device", default="cpu")
    p.add_argument("--threads", type=int, default=0, help="torch CPU threads (0 = torch's default)")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    device = torch.device(args.device)
    name = torch.cuda.get_device_name(device) if device.type == "cuda" else platform.processor() or "cpu"
    print(
        f"torch {torch.__version__}, device {device} ({name}), {torch.get_num_threads()} threads; "
        f"n = {args.parts} parts, Y = {args.hypotheses}, query {args.width}x{args.height}, "
        f"distances {args.distance!r}, ranks by {args.rank_method!r}; median per query"
    )
    header = "| D | M | LCD ms | ICD ms (ranks + fusion/pool) | (LCD+ICD)/LCD | queries/s |"
    print(header)
    print("| --- | --- | --- | --- | --- | --- |")
    for dim in args.dims:
        for size in args.sizes:
            repeats = args.repeats or (30 if size <= 100 else 10 if size <= 1000 else 5)
            r = bench_one(
                dim,
                size,
                parts=args.parts,
                hypotheses=args.hypotheses,
                width=args.width,
                height=args.height,
                repeats=repeats,
                rank_method=args.rank_method,
                distance=args.distance,
                device=device,
                seed=args.seed,
            )
            total = r["lcd"] + r["icd"]
            print(
                f"| {dim} | {size} | {1e3 * r['lcd']:.2f} | {1e3 * r['icd']:.2f} "
                f"({1e3 * r['ranks']:.2f} + {1e3 * r['fusion']:.2f}) | {total / r['lcd']:.2f} | "
                f"{1 / total:.1f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
