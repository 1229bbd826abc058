"""``PlaceNetModule``: Lightning training of :class:`PlaceNet` with a pytorch-metric-learning loss."""

from __future__ import annotations

from typing import Any

import lightning as L
import torch

from lcdicd_zoo.markers import Built, Optimizer, Scheduler
from lcdicd_zoo.models.place_net.torch_model import PlaceNet
from lcdicd_zoo.training.optim import lightning_optimizers


class PlaceNetModule(L.LightningModule):
    """Trains ``net`` on batches of ``{"crops": (B, 3, h, w), "labels": (B,)}`` (equal label = the same
    place and box, :mod:`lcdicd_zoo.models.place_net.crops`).

    ``loss``: a pytorch-metric-learning loss (e.g. ``MultiSimilarityLoss``) called as
    ``loss(embeddings, labels, pairs)``; ``miner`` (optional, e.g. ``MultiSimilarityMiner``) picks the
    informative pairs of each batch first. ``optimizer`` / ``scheduler``: ``_partial_`` configs, the
    scheduler stepped once per epoch.
    """

    def __init__(
        self,
        net: PlaceNet,
        loss: Built,  # a metric-learning loss (pytorch-metric-learning's)
        optimizer: Optimizer,  # a _partial_ torch optimiser
        miner: Built = None,  # null or a pair miner
        scheduler: Scheduler = None,  # null or a _partial_ torch LR scheduler
    ) -> None:
        super().__init__()
        self.save_hyperparameters(logger=False, ignore=["net", "loss", "miner"])
        self.net, self.loss, self.miner = net, loss, miner

    def forward(self, crops: torch.Tensor) -> torch.Tensor:
        return self.net(crops)

    def training_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        emb, labels = self.net(batch["crops"]), batch["labels"]
        pairs = self.miner(emb, labels) if self.miner is not None else None
        loss = self.loss(emb, labels, pairs)
        self.log("train/loss", loss, prog_bar=True, on_step=False, on_epoch=True, batch_size=len(labels))
        return loss

    def configure_optimizers(self):
        return lightning_optimizers(self.net.parameters(), self.hparams.optimizer, self.hparams.scheduler)
