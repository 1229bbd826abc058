"""``python -m lcdicd_zoo speed``: per-query LCD and ICD times for growing map sizes M."""

from __future__ import annotations

from omegaconf import DictConfig

from lcdicd_zoo.schema import validate
from lcdicd_zoo.speed import TABLE_HEADER, SpeedRow, SpeedSettings, describe, format_row, measure


def run(cfg: DictConfig) -> list[SpeedRow]:
    validate("speed", cfg)
    s = cfg.speed
    settings = SpeedSettings(
        dims=tuple(s.dims),
        sizes=tuple(s.sizes),
        parts=s.parts,
        hypotheses=s.hypotheses,
        width=s.width,
        height=s.height,
        repeats=s.repeats,
        rank_method=s.rank_method,
        distance=s.distance,
        device=s.device,
        threads=s.threads,
        seed=cfg.seed,
    )
    print(describe(settings))
    print(TABLE_HEADER, flush=True)
    # rows are printed as they finish: the 10,000-image cells take minutes
    return measure(settings, on_row=lambda row: print(format_row(row), flush=True))
