"""``SiameseModule``: Lightning training of a siamese change network on change masks."""

from __future__ import annotations

from typing import Any

import lightning as L
import torch

from lcdicd_zoo.markers import Optimizer, Scheduler
from lcdicd_zoo.models.siamese.loss import ChangeLoss
from lcdicd_zoo.training.optim import lightning_optimizers


class SiameseModule(L.LightningModule):
    """Trains ``net`` (:mod:`~lcdicd_zoo.models.siamese.torch_model`) on batches of
    ``{"reference", "query": (B, 3, h, w), "mask": (B, 1, h, w)}`` with ``loss`` on its logits.
    ``optimizer`` / ``scheduler``: ``_partial_`` configs, the scheduler stepped once per epoch."""

    def __init__(
        self,
        net: torch.nn.Module,
        loss: ChangeLoss,
        optimizer: Optimizer,  # a _partial_ torch optimiser
        scheduler: Scheduler = None,  # null or a _partial_ torch LR scheduler
    ) -> None:
        super().__init__()
        self.save_hyperparameters(logger=False, ignore=["net", "loss"])
        self.net, self.loss = net, loss

    def forward(self, reference: torch.Tensor, query: torch.Tensor) -> torch.Tensor:
        return self.net(reference, query)

    def training_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        loss = self.loss(self.net(batch["reference"], batch["query"]), batch["mask"])
        self.log(
            "train/loss", loss, prog_bar=True, on_step=False, on_epoch=True, batch_size=len(batch["mask"])
        )
        return loss

    def configure_optimizers(self):
        return lightning_optimizers(self.net.parameters(), self.hparams.optimizer, self.hparams.scheduler)
