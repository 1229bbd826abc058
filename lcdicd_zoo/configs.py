"""The config directory and config values as plain containers (a component's fingerprint: ``store.keys``)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf


def config_dir() -> Path:
    """The Hydra config directory: ``lcdicd_zoo/conf`` in a wheel, top-level ``conf/`` in a checkout."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "conf", here.parent / "conf"):
        if (candidate / "benchmark.yaml").is_file():
            return candidate
    raise RuntimeError(f"lcdicd_zoo: no config directory found next to {here} (broken install?)")


def to_plain(cfg: Mapping[str, Any] | DictConfig) -> dict[str, Any]:
    return OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
