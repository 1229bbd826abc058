"""``python -m lcdicd_zoo bench``: per-query LCD and ICD times for database sizes M (DESIGN.md §6)."""

from __future__ import annotations

from omegaconf import DictConfig

from lcdicd_zoo.retrieval import bench_icd


def run(cfg: DictConfig) -> None:
    b = cfg.bench
    argv = [
        "--dims", *map(str, b.dims), "--sizes", *map(str, b.sizes), "--parts", str(b.parts),
        "--hypotheses", str(b.hypotheses), "--width", str(b.width), "--height", str(b.height),
        "--repeats", str(b.repeats), "--rank-method", b.rank_method, "--distance", b.distance,
        "--device", b.device, "--threads", str(b.threads), "--seed", str(cfg.seed),
    ]  # fmt: skip
    bench_icd.main(argv)
