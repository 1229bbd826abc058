"""Train the generic AE on a benchmark's ``train`` images and export it to the model cache."""

from __future__ import annotations

import logging
import shutil
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import lightning as L
from torch.utils.data import DataLoader

from lcdicd_zoo.data.datamodule import BenchmarkDataModule
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.models.artefacts import artefact_dir, benchmark_fingerprint, find_or_train, publish
from lcdicd_zoo.models.generic_ae.lightning_model import GenericAE, export_weights
from lcdicd_zoo.models.training import build_trainer, effective_max_epochs

log = logging.getLogger(__name__)

KIND = "generic_ae"
QUIET_LOGGERS = ("lightning.pytorch.utilities.rank_zero", "lightning.fabric.utilities.seed")
WEIGHTS = "model.pt"


def network_kwargs(ae_cfg: Mapping[str, Any]) -> dict[str, Any]:
    n = ae_cfg["network"]
    return {
        "in_channels": 3,
        "channels": [int(c) for c in n["channels"]],
        "kernel_size": int(n["kernel_size"]),
        "norm": str(n["norm"]),
        "input_size": [int(s) for s in n["input_size"]],
    }


def cache_payload(
    bench: Benchmark, ae_cfg: Mapping[str, Any], trainer_cfg: Mapping[str, Any], seed: int
) -> dict:
    """Everything the trained weights depend on (not where they are written or how progress is shown)."""
    return {
        "kind": KIND,
        "benchmark": benchmark_fingerprint(bench),
        **fit_payload(ae_cfg, trainer_cfg, seed),
        "val_fraction": float(ae_cfg["val_fraction"]),
    }


def fit_payload(ae_cfg: Mapping[str, Any], trainer_cfg: Mapping[str, Any], seed: int) -> dict[str, Any]:
    """The settings of one AE fit that its weights depend on; part of every AE model's cache key."""
    return {
        "network": network_kwargs(ae_cfg),
        "optimizer": ae_cfg["optimizer"],
        "lr": float(ae_cfg["lr"]),
        "weight_decay": float(ae_cfg["weight_decay"]),
        "scheduler": ae_cfg["scheduler"],
        "batch_size": int(ae_cfg["batch_size"]),
        "max_epochs": effective_max_epochs(trainer_cfg, ae_cfg["max_epochs"]),
        "seed": int(seed),
    }


def cached_dir(
    bench: Benchmark, ae_cfg: Mapping[str, Any], trainer_cfg: Mapping[str, Any], seed: int
) -> Path:
    return artefact_dir(KIND, cache_payload(bench, ae_cfg, trainer_cfg, seed), ae_cfg.get("cache_dir"))


def build_module(ae_cfg: Mapping[str, Any], preview_dir: Path | None) -> GenericAE:
    return GenericAE(
        network=network_kwargs(ae_cfg),
        optimizer=ae_cfg["optimizer"],
        lr=float(ae_cfg["lr"]),
        weight_decay=float(ae_cfg["weight_decay"]),
        scheduler=ae_cfg["scheduler"],
        n_previews=int(ae_cfg["n_previews"]),
        preview_dir=str(preview_dir) if preview_dir is not None else None,
    )


def fit(
    module: L.LightningModule,
    train_loader: DataLoader,
    val_loader: DataLoader | None,
    trainer_cfg: Mapping[str, Any],
    run_dir: Path,
    default_max_epochs: int,
    progress: bool | None = None,
) -> tuple[L.Trainer, float]:
    """One Lightning fit with the project's trainer; returns the trainer and the fit's seconds."""
    monitor = "val/loss" if val_loader is not None else "train/loss"
    # One of many small fits (a cluster's AE): keep Lightning's per-fit banner (devices, tips) quiet.
    quiet = [logging.getLogger(n) for n in QUIET_LOGGERS] if progress is False else []
    levels = [lg.level for lg in quiet]
    for lg in quiet:
        lg.setLevel(logging.WARNING)
    try:
        trainer = build_trainer(trainer_cfg, run_dir, default_max_epochs, monitor=monitor, progress=progress)
        t0 = time.perf_counter()
        trainer.fit(module, train_dataloaders=train_loader, val_dataloaders=val_loader)
    finally:
        for lg, level in zip(quiet, levels, strict=True):
            lg.setLevel(level)
    return trainer, time.perf_counter() - t0


def train_generic_ae(
    bench: Benchmark,
    ae_cfg: Mapping[str, Any],
    trainer_cfg: Mapping[str, Any],
    seed: int,
    run_dir: Path,
) -> tuple[GenericAE, Path | None]:
    """Fit on the train role (seeded, validation hold-out) and export to the cache.

    Returns the module and the cache folder (None under ``fast_dev_run``: a smoke run is not a model).
    """
    L.seed_everything(seed, workers=True)
    net_kwargs = network_kwargs(ae_cfg)
    dm = BenchmarkDataModule(
        bench,
        image_size=net_kwargs["input_size"],
        batch_size=int(ae_cfg["batch_size"]),
        val_fraction=float(ae_cfg["val_fraction"]),
        num_workers=int(ae_cfg.get("num_workers", 0)),
        seed=seed,
    )
    module = build_module(ae_cfg, run_dir / "previews")
    val = dm.val_dataloader() if dm.val_idx else None
    trainer, seconds = fit(module, dm.train_dataloader(), val, trainer_cfg, run_dir, ae_cfg["max_epochs"])
    if trainer_cfg.get("fast_dev_run"):
        log.info("generic_ae: fast_dev_run, nothing exported")
        return module, None
    if not trainer.is_global_zero:
        return module, None
    payload = cache_payload(bench, ae_cfg, trainer_cfg, seed)
    folder = cached_dir(bench, ae_cfg, trainer_cfg, seed)
    tmp = folder.with_name(folder.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    export_weights(module.net.cpu(), net_kwargs, tmp / WEIGHTS, extra={"key": payload})
    metrics = {k: float(v) for k, v in trainer.callback_metrics.items()}
    publish(
        tmp,
        folder,
        {
            "kind": KIND,
            "weights": WEIGHTS,
            "feature_dim": module.net.feature_dim,
            "key": payload,
            "train_images": len(dm.train_idx),
            "val_images": len(dm.val_idx),
            "fit_seconds": seconds,
            "final_metrics": metrics,
            "run_dir": str(run_dir),
        },
        run_dir,
    )
    log.info("generic_ae: trained in %.1f s, exported to %s", seconds, folder)
    return module, folder


def find_or_train_generic_ae(
    bench: Benchmark,
    ae_cfg: Mapping[str, Any],
    trainer_cfg: Mapping[str, Any],
    seed: int,
    *,
    train_missing: bool,
    work_dir: Path,
) -> Path:
    """The weights file for this benchmark and config: ``ae_cfg.checkpoint``, the cache, or trained now."""
    if ae_cfg.get("checkpoint"):
        path = Path(ae_cfg["checkpoint"]).expanduser()
        if not path.is_file():
            raise UserError(f"generic_ae.checkpoint={path}: no such file")
        return path
    folder = cached_dir(bench, ae_cfg, trainer_cfg, seed)
    folder = find_or_train(
        "generic_ae",
        folder,
        lambda: train_generic_ae(bench, ae_cfg, trainer_cfg, seed, work_dir)[1],
        train_missing=train_missing,
        command="python -m lcdicd_zoo train model=generic_ae",
    )
    return folder / WEIGHTS
