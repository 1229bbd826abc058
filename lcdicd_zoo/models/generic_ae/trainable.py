"""The generic AE as the model cache trains it: the ``train`` images, a seeded hold-out, one fit."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import lightning as L
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig
from torch import nn

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.datamodule import BenchmarkDataModule
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.markers import Batch, Checkpoint, Epochs, Fraction, NonNegativeInt
from lcdicd_zoo.models.exported import WEIGHTS, FeatureNetwork
from lcdicd_zoo.models.generic_ae.lightning_model import GenericAE
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder
from lcdicd_zoo.models.generic_ae.weights import export_weights
from lcdicd_zoo.training import fit

log = logging.getLogger(__name__)


class GenericAETrainable(FeatureNetwork):
    """``conf/model/generic_ae.yaml``: a :class:`GenericAE` module config and its training budget.

    ``module`` stays a config (``_recursive_: false``) so every fit builds a fresh, seeded network.
    The key of the cache entry is the module config, ``max_epochs``, ``batch_size`` and
    ``val_fraction``; ``num_workers`` does not change the weights (seeded workers) and is not in it.
    """

    network = ConvAutoencoder
    graph_name = "generic_ae_feature"  # the paper's feature (``feature=generic_ae``) from a decoded image
    graph_steps = "the AE's encoder, flattened, L2-normalised"

    @staticmethod
    def net_dim(net: ConvAutoencoder) -> int:
        return int(net.feature_dim)

    def __init__(
        self,
        name: str,
        module: DictConfig,  # a GenericAE config, built when it trains
        max_epochs: Epochs,
        batch_size: Batch,
        val_fraction: Fraction,
        num_workers: NonNegativeInt = 0,
        checkpoint: Checkpoint = None,
    ) -> None:
        self.name, self.module = name, module
        self.max_epochs, self.batch_size = int(max_epochs), int(batch_size)
        self.val_fraction, self.num_workers = float(val_fraction), int(num_workers)
        self.checkpoint = checkpoint
        net = module["net"]
        self.input_size = (int(net["input_size"][0]), int(net["input_size"][1]))
        self.feature_dim = ConvAutoencoder.feature_dim_for(net["channels"], self.input_size)

    def key(self, bench: Benchmark, context: RunContext) -> dict[str, Any]:
        return {
            "module": to_plain(self.module),
            "max_epochs": self.max_epochs,
            "batch_size": self.batch_size,
            "val_fraction": self.val_fraction,
        }

    def build_module(self, preview_dir: Path | None = None) -> GenericAE:
        return instantiate(self.module, preview_dir=str(preview_dir) if preview_dir is not None else None)

    def fit(
        self, bench: Benchmark, context: RunContext, out: Path, run_dir: Path, checkpoints: Path
    ) -> dict[str, Any] | None:
        L.seed_everything(context.seed, workers=True)
        dm = BenchmarkDataModule(
            bench,
            image_size=self.input_size,
            batch_size=self.batch_size,
            val_fraction=self.val_fraction,
            num_workers=self.num_workers,
            seed=context.seed,
        )
        module = self.build_module(run_dir / "previews")
        val = dm.val_dataloader() if dm.val_idx else None
        trainer, seconds = fit(
            module, dm.train_dataloader(), val, context.trainer, run_dir, self.max_epochs,
            checkpoint_dir=checkpoints,
        )  # fmt: skip
        if context.trainer.get("fast_dev_run") or not trainer.is_global_zero:
            return None
        export_weights(module.net.cpu(), out / WEIGHTS)
        log.info("%s: trained in %.1f s", self.name, seconds)
        return {
            "weights": WEIGHTS,
            "feature_dim": module.net.feature_dim,
            "train_images": len(dm.train_idx),
            "val_images": len(dm.val_idx),
            "fit_seconds": seconds,
            "final_metrics": {k: float(v) for k, v in trainer.callback_metrics.items()},
        }

    def graph_module(self, net: ConvAutoencoder) -> nn.Module:
        return NormalizedEncoder(net).eval()


class NormalizedEncoder(nn.Module):
    """``forward(crops)`` = ``net.encode(crops, normalize=True)``: what ``feature=generic_ae`` computes."""

    def __init__(self, net: ConvAutoencoder) -> None:
        super().__init__()
        self.net = net

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        return self.net.encode(crops, normalize=True)
