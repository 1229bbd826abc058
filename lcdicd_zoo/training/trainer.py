"""One way to build a Lightning Trainer from the ``trainer`` config group, and one way to run a fit.

Every key of ``trainer`` is passed to ``lightning.Trainer`` unchanged. The epoch budget is the
model's own (``generic_ae.max_epochs``, ``ae_baseline.budget``: its LR schedule is annealed over
it), so ``trainer.max_epochs`` must stay null; any other value is refused, like the keys we set
ourselves: a CSV logger (and TensorBoard when installed), a ModelCheckpoint with ``last.ckpt``, and
``default_root_dir``. Commands call :func:`trainer_kwargs` before any work, so a bad key fails first.
A fit whose checkpoint folder holds a ``resume.ckpt`` (the latest epoch of a killed run) resumes from it
(:mod:`lcdicd_zoo.training.resume`; read with ``weights_only=True``, nothing in it can run code).
"""

from __future__ import annotations

import importlib.util
import inspect
import logging
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import lightning as L
import torch
from lightning.pytorch.callbacks import ModelCheckpoint
from lightning.pytorch.loggers import CSVLogger, TensorBoardLogger
from torch.utils.data import DataLoader

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.training.resume import RESUME, PlainCheckpoint, RandomStateCheckpoint, resume_checkpoint

RESERVED = ("logger", "callbacks", "default_root_dir", "enable_checkpointing", "max_epochs", "max_steps")
log = logging.getLogger(__name__)

QUIET_LOGGERS = ("lightning.pytorch.utilities.rank_zero", "lightning.fabric.utilities.seed")


def trainer_kwargs(trainer_cfg: Mapping[str, Any], max_epochs: int) -> dict[str, Any]:
    """The Trainer's keyword arguments: the config's, plus the model's epoch budget. ``max_steps`` is
    reserved too: a budget in steps is a stopping callback (:mod:`lcdicd_zoo.training.budget`)."""
    kwargs = dict(trainer_cfg)
    if kwargs.get("max_epochs", 0) is None:  # the config's placeholder: the model's budget applies
        del kwargs["max_epochs"]
    clash = sorted(set(kwargs) & set(RESERVED))
    if clash == ["max_epochs"]:
        raise ConfigError(
            "trainer.max_epochs: the epoch budget belongs to the model (its LR schedule is annealed over "
            "it); set generic_ae.max_epochs / ae_baseline.budget instead"
        )
    if clash:
        raise ConfigError(
            f"trainer.{clash[0]} is set by lcdicd_zoo itself; remove it from the trainer config"
        )
    kwargs["max_epochs"] = int(max_epochs)
    return kwargs


def build_trainer(
    trainer_cfg: Mapping[str, Any],
    root_dir: Path,
    max_epochs: int,
    *,
    monitor: str | None = "val/loss",
    progress: bool | None = None,
    checkpoint_dir: Path | None = None,
    generators: Sequence[torch.Generator] = (),
    lean: bool = False,
    callbacks: Sequence[L.Callback] = (),
) -> L.Trainer:
    """``progress=False`` (one of many small fits) also hides the model summary unless the config sets it.
    Checkpoints go to ``checkpoint_dir`` (default ``root_dir/checkpoints``); they hold the random states
    of the global generators and of ``generators`` (the train loader's own), so a resumed fit draws the
    same shuffles as an uninterrupted one.

    ``lean=True`` (one of many small fits: a cluster AE) keeps only what resuming needs: no logger (the
    caller records what it needs, e.g. the final loss) and ``resume.ckpt`` alone, without the best /
    ``last.ckpt`` pair. ``callbacks`` are added before the checkpoint callbacks (a stopping rule)."""
    kwargs = trainer_kwargs(trainer_cfg, max_epochs)
    if progress is not None:
        kwargs["enable_progress_bar"] = progress
        if not progress:
            kwargs.setdefault("enable_model_summary", False)
    root_dir.mkdir(parents=True, exist_ok=True)
    loggers: list | bool = False
    if not lean:
        loggers = [CSVLogger(save_dir=str(root_dir), name="logs")]
        if importlib.util.find_spec("tensorboard") is not None:
            loggers.append(TensorBoardLogger(save_dir=str(root_dir), name="tensorboard"))
    best = ModelCheckpoint(
        dirpath=str(checkpoint_dir or root_dir / "checkpoints"),
        filename="epoch{epoch:03d}",
        auto_insert_metric_name=False,
        monitor=monitor,
        save_last=True,
        save_top_k=1,
    )
    resume = ModelCheckpoint(  # the latest epoch, every epoch: what a rerun resumes from
        dirpath=str(checkpoint_dir or root_dir / "checkpoints"),
        filename=RESUME.removesuffix(".ckpt"),
        monitor=None,
        save_top_k=1,
        save_on_train_epoch_end=True,
        enable_version_counter=False,
    )
    plain = PlainCheckpoint()  # every checkpoint loads with weights_only=True
    return L.Trainer(
        default_root_dir=str(root_dir),
        logger=loggers,
        callbacks=[RandomStateCheckpoint(generators), *callbacks, *([] if lean else [best]), resume, plain],
        enable_checkpointing=True,
        **kwargs,
    )


def fit(
    module: L.LightningModule,
    train_loader: DataLoader,
    val_loader: DataLoader | None,
    trainer_cfg: Mapping[str, Any],
    run_dir: Path,
    max_epochs: int,
    progress: bool | None = None,
    checkpoint_dir: Path | None = None,
    lean: bool = False,
    callbacks: Sequence[L.Callback] = (),
) -> tuple[L.Trainer, float]:
    """One Lightning fit with the project's trainer; returns the trainer and the fit's seconds.

    With a ``resume.ckpt`` in ``checkpoint_dir`` (a killed run's) the fit resumes from it.
    ``lean`` and ``callbacks``: as in :func:`build_trainer`.
    """
    monitor = "val/loss" if val_loader is not None else "train/loss"
    # One of many small fits (a cluster's AE): keep Lightning's per-fit banner (devices, tips) quiet.
    quiet = [logging.getLogger(n) for n in QUIET_LOGGERS] if progress is False else []
    levels = [lg.level for lg in quiet]
    for lg in quiet:
        lg.setLevel(logging.WARNING)
    try:
        trainer = build_trainer(
            trainer_cfg, run_dir, max_epochs, monitor=monitor, progress=progress,
            checkpoint_dir=checkpoint_dir,
            generators=[g for g in (getattr(train_loader, "generator", None),) if g is not None],
            lean=lean, callbacks=callbacks,
        )  # fmt: skip
        resume = resume_checkpoint(checkpoint_dir) if not trainer_cfg.get("fast_dev_run") else None
        if resume is not None:
            log.info("resuming the fit from %s", resume)
        resume_kwargs: dict[str, Any] = {}
        if resume is not None:  # checked by resume_checkpoint; Lightning reads it the same safe way
            resume_kwargs["ckpt_path"] = str(resume)
            if "weights_only" in inspect.signature(trainer.fit).parameters:  # Lightning >= 2.4
                resume_kwargs["weights_only"] = True
        t0 = time.perf_counter()
        trainer.fit(module, train_dataloaders=train_loader, val_dataloaders=val_loader, **resume_kwargs)
    finally:
        for lg, level in zip(quiet, levels, strict=True):
            lg.setLevel(level)
    return trainer, time.perf_counter() - t0
