"""Schemas of the keys every command shares: seed and caches, the ``data`` group, the ``trainer`` group."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any, Literal

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.markers import Custom, Len, Limit, Min, NonNegativeInt, PositiveInt, Rule, Seed
from lcdicd_zoo.schema.paths import (
    ACCELERATOR_AVAILABLE,
    ACCELERATORS,
    BENCHMARK_DIR,
    WRITABLE_DIR,
)
from lcdicd_zoo.schema.types import check

Folder = Annotated[str, WRITABLE_DIR]


@dataclass
class Common:
    """``conf/common.yaml``."""

    seed: Seed
    cache_dir: Folder | None
    cache_on_mismatch: Literal["rebuild", "refuse"]
    output_dir: Any  # resolved by Hydra at run time


def _generator(value: Any, key: str) -> None:
    from lcdicd_zoo.data.synthetic import SyntheticConfig

    if not isinstance(value, dict):
        raise ConfigError(f"{key}: expected a config node, got {value!r}")
    try:
        SyntheticConfig.from_dict(value).validate()
    except (TypeError, ValueError, KeyError) as exc:
        msg = str(exc).strip("'\"")
        field = msg.removeprefix("generator.")
        raise ConfigError(f"{key}.{field}" if field != msg else f"{key}: {msg}") from exc


@dataclass
class SyntheticData:
    """``conf/data/synthetic*.yaml``: the embedded generator."""

    kind: Literal["synthetic"]
    preset: str
    cache_dir: Folder | None
    export_dir: Folder | None
    workers: Annotated[int, Min(1), Limit(1024)]
    generator: Annotated[Any, Custom(_generator)]


@dataclass
class FolderData:
    """``conf/data/folder.yaml``: a format-v1 folder on disk."""

    kind: Literal["folder"]
    root: Annotated[str, BENCHMARK_DIR]
    check_images: bool
    export_dir: Folder | None
    cache_dir: Folder | None = None


def check_data(node: Any, key: str = "data") -> None:
    kind = node.get("kind") if isinstance(node, dict) else None
    schema = {"synthetic": SyntheticData, "folder": FolderData}.get(kind)
    if schema is None:
        raise ConfigError(f"{key}.kind: expected one of 'synthetic', 'folder', got {kind!r}")
    check(schema, node, key)
    export = node.get("export_dir")
    if kind == "folder" and export and str(export) == str(node.get("root")):
        raise ConfigError(f"{key}.export_dir: the same folder as data.root ({export}); name another one")


PRECISIONS = (
    "64-true", "64", 64, "32-true", "32", 32, "16-mixed", "16", 16, "bf16-mixed", "bf16",
    "16-true", "bf16-true", "transformer-engine", "transformer-engine-float16",
)  # fmt: skip
#: Trainer keys lcdicd_zoo sets itself (see lcdicd_zoo.training.trainer)
RESERVED = ("logger", "callbacks", "default_root_dir", "enable_checkpointing")


def _precision(value: Any) -> str | None:
    return None if any(type(value) is type(p) and value == p for p in PRECISIONS) else "unknown precision"


Accelerator = Annotated[
    str,
    Rule(lambda v: None if v in ACCELERATORS else "unknown", what=" | ".join(ACCELERATORS)),
    ACCELERATOR_AVAILABLE,
]
Precision = Annotated[
    Any, Rule(_precision, what="a Lightning precision (32-true, 16-mixed, bf16-mixed, ...)")
]
Devices = PositiveInt | Literal[-1, "auto"] | Annotated[list[NonNegativeInt], Len(1)]


@dataclass
class Trainer:
    """``conf/trainer/default.yaml``: the keys it ships, checked; any other Trainer argument passes."""

    OPEN = True

    accelerator: Accelerator = "cpu"
    devices: Devices = 1
    strategy: str = "auto"
    max_epochs: Any = None  # must stay null: check_node says why
    precision: Precision = "32-true"
    fast_dev_run: bool | NonNegativeInt = False
    deterministic: bool | Literal["warn"] = True
    log_every_n_steps: PositiveInt = 50
    enable_progress_bar: bool = True
    num_sanity_val_steps: Annotated[int, Min(-1)] = 2

    @staticmethod
    def check_node(node: Any, key: str) -> None:
        if node.get("max_epochs") is not None:
            raise ConfigError(
                "trainer.max_epochs: the epoch budget belongs to the model (its LR schedule is annealed over "
                "it); set generic_ae.max_epochs / ae_baseline.budget instead"
            )
        clash = sorted(set(node) & set(RESERVED))
        if clash:
            raise ConfigError(
                f"trainer.{clash[0]} is set by lcdicd_zoo itself; remove it from the trainer config"
            )
