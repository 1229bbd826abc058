"""One way to build a Lightning Trainer from the ``trainer`` config group, shared by every model.

Every key of ``trainer`` is passed to ``lightning.Trainer`` unchanged, except ``max_epochs: null``,
which means "the model's own default" (``generic_ae.max_epochs``, ``ae_baseline.max_epochs``). We
add only a CSV logger (and TensorBoard when installed), a ModelCheckpoint with ``last.ckpt``, and
``default_root_dir``; a key that collides with those is refused rather than silently replaced.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import lightning as L
from lightning.pytorch.callbacks import ModelCheckpoint
from lightning.pytorch.loggers import CSVLogger, TensorBoardLogger

from lcdicd_zoo.errors import ConfigError

RESERVED = ("logger", "callbacks", "default_root_dir", "enable_checkpointing")


def trainer_kwargs(trainer_cfg: Mapping[str, Any], default_max_epochs: int) -> dict[str, Any]:
    kwargs = dict(trainer_cfg)
    clash = sorted(set(kwargs) & set(RESERVED))
    if clash:
        raise ConfigError(
            f"trainer.{clash[0]} is set by lcdicd_zoo itself; remove it from the trainer config"
        )
    if kwargs.get("max_epochs") is None:
        kwargs["max_epochs"] = int(default_max_epochs)
    return kwargs


def effective_max_epochs(trainer_cfg: Mapping[str, Any], default_max_epochs: int) -> int:
    return int(trainer_kwargs(trainer_cfg, default_max_epochs)["max_epochs"])


def build_trainer(
    trainer_cfg: Mapping[str, Any],
    root_dir: Path,
    default_max_epochs: int,
    *,
    monitor: str | None = "val/loss",
    progress: bool | None = None,
) -> L.Trainer:
    """``progress=False`` (one of many small fits) also hides the model summary unless the config sets it."""
    kwargs = trainer_kwargs(trainer_cfg, default_max_epochs)
    if progress is not None:
        kwargs["enable_progress_bar"] = progress
        if not progress:
            kwargs.setdefault("enable_model_summary", False)
    root_dir.mkdir(parents=True, exist_ok=True)
    loggers: list = [CSVLogger(save_dir=str(root_dir), name="logs")]
    if importlib.util.find_spec("tensorboard") is not None:
        loggers.append(TensorBoardLogger(save_dir=str(root_dir), name="tensorboard"))
    checkpoint = ModelCheckpoint(
        dirpath=str(root_dir / "checkpoints"),
        filename="epoch{epoch:03d}",
        auto_insert_metric_name=False,
        monitor=monitor,
        save_last=True,
        save_top_k=1,
    )
    return L.Trainer(
        default_root_dir=str(root_dir),
        logger=loggers,
        callbacks=[checkpoint],
        enable_checkpointing=True,
        **kwargs,
    )
