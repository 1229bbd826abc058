"""``python -m lcdicd_zoo speed``: per-query LCD and ICD times for growing map sizes M, per map index."""

from __future__ import annotations

from collections.abc import Callable

from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from lcdicd_zoo.configs import config_dir
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.retrieval.index import MapIndex
from lcdicd_zoo.schema import validate
from lcdicd_zoo.speed import TABLE_HEADER, SpeedRow, SpeedSettings, describe, format_row, measure


def index_factories(names: list[str], overrides: DictConfig | None) -> dict[str, Callable[[], MapIndex]]:
    """``conf/index/<name>.yaml`` for each name, with ``speed.index_overrides.<name>`` merged on top."""
    out: dict[str, Callable[[], MapIndex]] = {}
    for name in names:
        path = config_dir() / "index" / f"{name}.yaml"
        if not path.is_file():
            known = sorted(p.stem for p in (config_dir() / "index").glob("*.yaml"))
            raise ConfigError(f"speed.indexes: unknown index {name!r}; choose from {known}")
        cfg = OmegaConf.merge(OmegaConf.load(path), (overrides or {}).get(name) or {})
        out[name] = lambda cfg=cfg: instantiate(cfg)
    return out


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
        views=s.views,
        noise=s.noise,
    )
    indexes = index_factories(list(s.indexes), s.get("index_overrides"))
    if "dense" in indexes:  # speed.distance / speed.rank_method are dense's knobs
        indexes["dense"] = index_factories(
            ["dense"], OmegaConf.create({"dense": {"distance": s.distance, "rank_method": s.rank_method}})
        )["dense"]
    print(describe(settings))
    print(TABLE_HEADER, flush=True)
    # rows are printed as they finish: the large cells take minutes
    return measure(settings, on_row=lambda row: print(format_row(row), flush=True), indexes=indexes)
