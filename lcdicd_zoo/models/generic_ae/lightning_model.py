"""``GenericAE``: Lightning training of the paper's autoencoder (MSE, reconstruction previews)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import lightning as L
import numpy as np
import torch
import torch.nn.functional as F

from lcdicd_zoo.data.format_v1 import write_image
from lcdicd_zoo.markers import Optimizer, PositiveInt, Scheduler
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder
from lcdicd_zoo.training.optim import lightning_optimizers


class GenericAE(L.LightningModule):
    """Trains ``net`` on batches of ``{"image": (B, 3, H, W)}`` in [0, 1] with an MSE loss.

    ``optimizer`` is called with the network's parameters (a ``_partial_`` config, e.g. of
    ``torch.optim.Adam``); ``scheduler`` (optional) with ``optimizer=`` and stepped once per epoch.
    ``preview_dir``: where ``recon_epoch<NNN>.png`` (top row inputs, bottom row reconstructions of
    the first validation batch) is written after each validation epoch; None writes nothing.
    """

    def __init__(
        self,
        net: ConvAutoencoder,
        optimizer: Optimizer,  # a _partial_ torch optimiser
        scheduler: Scheduler = None,  # null or a _partial_ torch LR scheduler
        n_previews: PositiveInt = 8,
        preview_dir: str | None = None,
        scheduler_interval: Literal["epoch", "step"] = "epoch",
    ) -> None:
        super().__init__()
        self.save_hyperparameters(logger=False, ignore=["net"])
        self.net = net
        self._preview_batch: torch.Tensor | None = None

    def forward(self, x: torch.Tensor):
        return self.net(x)

    def _loss(self, batch: dict[str, Any]) -> tuple[torch.Tensor, torch.Tensor]:
        x = batch["image"]
        recon = self.net(x).reconstruction
        return F.mse_loss(recon, x), recon

    def training_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        loss, _ = self._loss(batch)
        self.log(
            "train/loss",
            loss,
            prog_bar=True,
            on_step=False,
            on_epoch=True,
            batch_size=len(batch["image"]),
            sync_dist=True,
        )
        return loss

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        loss, recon = self._loss(batch)
        self.log(
            "val/loss", loss, prog_bar=True, on_epoch=True, batch_size=len(batch["image"]), sync_dist=True
        )
        if batch_idx == 0:
            n = self.hparams.n_previews
            self._preview_batch = torch.cat([batch["image"][:n], recon[:n]]).detach().cpu()
        return loss

    def on_validation_epoch_end(self) -> None:
        if self._preview_batch is None or self.hparams.preview_dir is None or self.trainer.sanity_checking:
            return
        if self.trainer.is_global_zero:
            path = Path(self.hparams.preview_dir) / f"recon_epoch{self.current_epoch:03d}.png"
            write_image(path, preview_grid(self._preview_batch, rows=2))
        self._preview_batch = None

    def configure_optimizers(self):
        hp = self.hparams
        return lightning_optimizers(self.net.parameters(), hp.optimizer, hp.scheduler, hp.scheduler_interval)


def preview_grid(images: torch.Tensor, rows: int) -> np.ndarray:
    """(N, 3, H, W) in [0, 1] -> an RGB uint8 grid of ``rows`` rows (N divisible by rows)."""
    n, _, h, w = images.shape
    cols = n // rows
    grid = images[: rows * cols].clamp(0, 1).reshape(rows, cols, 3, h, w).permute(0, 3, 1, 4, 2)
    return (grid.reshape(rows * h, cols * w, 3).numpy() * 255).round().astype(np.uint8)
