"""The config directory, config values as plain containers, and the fingerprint of a built component."""

from __future__ import annotations

import dataclasses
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


def fingerprint(component: Any) -> dict[str, Any]:
    """``{"_target_": <import path>, **constructor arguments}`` of a dataclass component.

    This is the component's config as ``hydra.utils.instantiate`` read it, so a cache keyed on it
    changes exactly when the config does.
    """
    if not dataclasses.is_dataclass(component) or isinstance(component, type):
        raise TypeError(
            f"{type(component).__name__} is not a dataclass instance: it has no config fingerprint"
        )
    own = getattr(component, "fingerprint", None)
    if callable(own):  # a component holding weights (proposal=detector) keys on what it loaded
        return own()
    cls = type(component)
    return {"_target_": f"{cls.__module__}.{cls.__qualname__}", **dataclasses.asdict(component)}
