"""``GenericAE``: Lightning training of the paper's autoencoder (MSE, reconstruction previews)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import lightning as L
import numpy as np
import torch
import torch.nn.functional as F

from lcdicd_zoo.data.format_v1 import write_image
from lcdicd_zoo.models.generic_ae.torch_model import ConvAutoencoder

OPTIMIZERS = ("adam", "adamw", "sgd")
SCHEDULERS = ("none", "cosine")


class GenericAE(L.LightningModule):
    """Trains a :class:`ConvAutoencoder` on batches of ``{"image": (B, 3, H, W)}`` in [0, 1].

    ``preview_dir``: where ``recon_epoch<NNN>.png`` (top row inputs, bottom row reconstructions of
    the first validation batch) is written after each validation epoch; None writes nothing.
    """

    def __init__(
        self,
        network: dict[str, Any] | None = None,
        optimizer: str = "adam",
        lr: float = 1e-3,
        weight_decay: float = 0.0,
        scheduler: str = "none",
        n_previews: int = 8,
        preview_dir: str | None = None,
    ) -> None:
        super().__init__()
        if optimizer not in OPTIMIZERS:
            raise ValueError(f"optimizer must be one of {OPTIMIZERS}, got {optimizer!r}")
        if scheduler not in SCHEDULERS:
            raise ValueError(f"scheduler must be one of {SCHEDULERS}, got {scheduler!r}")
        self.save_hyperparameters()
        self.net = ConvAutoencoder(**(network or {}))
        self._preview_batch: torch.Tensor | None = None

    def forward(self, x: torch.Tensor):
        return self.net(x)

    def encode(self, x: torch.Tensor, normalize: bool = False) -> torch.Tensor:
        return self.net.encode(x, normalize=normalize)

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
        h = self.hparams
        params = self.net.parameters()
        if h.optimizer == "adam":
            opt = torch.optim.Adam(params, lr=h.lr, weight_decay=h.weight_decay)
        elif h.optimizer == "adamw":
            opt = torch.optim.AdamW(params, lr=h.lr, weight_decay=h.weight_decay)
        else:
            opt = torch.optim.SGD(params, lr=h.lr, momentum=0.9, weight_decay=h.weight_decay)
        if h.scheduler == "cosine":
            max_epochs = max(1, int(self.trainer.max_epochs or 1))
            return {
                "optimizer": opt,
                "lr_scheduler": torch.optim.lr_scheduler.CosineAnnealingLR(opt, max_epochs),
            }
        return opt


def preview_grid(images: torch.Tensor, rows: int) -> np.ndarray:
    """(N, 3, H, W) in [0, 1] -> an RGB uint8 grid of ``rows`` rows (N divisible by rows)."""
    n, _, h, w = images.shape
    cols = n // rows
    grid = images[: rows * cols].clamp(0, 1).reshape(rows, cols, 3, h, w).permute(0, 3, 1, 4, 2)
    return (grid.reshape(rows * h, cols * w, 3).numpy() * 255).round().astype(np.uint8)


def export_weights(
    net: ConvAutoencoder, network: dict[str, Any], path: Path, extra: dict | None = None
) -> Path:
    """Save the plain network (state dict + constructor args); loads with ``weights_only=True``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {"network": _plain(network), "state_dict": net.state_dict(), "extra": _plain(extra or {})}
    torch.save(payload, path)
    return path


def load_network(path: Path, map_location: str = "cpu") -> ConvAutoencoder:
    """The :class:`ConvAutoencoder` saved by :func:`export_weights` (weights_only: no code is unpickled)."""
    if not Path(path).is_file():
        raise FileNotFoundError(f"{path}: no trained weights there")
    payload = torch.load(path, map_location=map_location, weights_only=True)
    net = ConvAutoencoder(**payload["network"])
    net.load_state_dict(payload["state_dict"])
    return net.eval()


def _plain(value: Any) -> Any:
    """Lists/tuples/dicts of primitives only, so the payload stays weights_only-loadable."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, Sequence) and not isinstance(value, str):
        return [_plain(v) for v in value]
    return value
