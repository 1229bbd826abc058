"""``ProposalNet``: Lightning training of :class:`ObjectnessNet` (CenterNet losses, one class)."""

from __future__ import annotations

from typing import Any

import lightning as L
import torch
import torch.nn.functional as F

from lcdicd_zoo.markers import Optimizer, Scheduler, Weight
from lcdicd_zoo.models.proposal_net.torch_model import ObjectnessNet
from lcdicd_zoo.training.optim import lightning_optimizers


def focal_loss(logits: torch.Tensor, target: torch.Tensor, n_objects: torch.Tensor) -> torch.Tensor:
    """CenterNet's penalty-reduced focal loss (alpha 2, beta 4) on the heat map, per object."""
    p = logits.sigmoid().clamp(1e-4, 1 - 1e-4)
    pos = target.eq(1).to(logits.dtype)
    pos_loss = -torch.log(p) * (1 - p) ** 2 * pos
    neg_loss = -torch.log(1 - p) * p**2 * (1 - target) ** 4 * (1 - pos)
    return (pos_loss.sum() + neg_loss.sum()) / n_objects.clamp_min(1)


class ProposalNet(L.LightningModule):
    """Trains ``net`` on batches of ``{"image", "heat", "size", "offset", "centre"}`` (targets of
    :func:`lcdicd_zoo.models.proposal_net.trainable.targets`): the focal heat-map loss plus
    ``size_weight`` times the L1 of log size and the L1 of the offset at the object centres.

    ``optimizer`` is called with the network's parameters (a ``_partial_`` config); ``scheduler``
    (optional) with ``optimizer=`` and stepped once per epoch.
    """

    def __init__(
        self,
        net: ObjectnessNet,
        optimizer: Optimizer,  # a _partial_ torch optimiser
        scheduler: Scheduler = None,  # null or a _partial_ torch LR scheduler
        size_weight: Weight = 0.1,
    ) -> None:
        super().__init__()
        self.save_hyperparameters(logger=False, ignore=["net"])
        self.net = net

    def forward(self, x: torch.Tensor):
        return self.net(x)

    def _loss(self, batch: dict[str, Any]) -> torch.Tensor:
        heads = self.net(batch["image"])
        centre = batch["centre"]  # (B, h, w) bool: the cell holding an object's centre
        n = centre.sum().to(heads.heat.dtype)
        heat = focal_loss(heads.heat[:, 0], batch["heat"], n)
        m = centre[:, None].expand_as(heads.size)
        size = F.l1_loss(heads.size[m], batch["size"][m], reduction="sum") / n.clamp_min(1)
        offset = F.l1_loss(heads.offset[m], batch["offset"][m], reduction="sum") / n.clamp_min(1)
        return heat + self.hparams.size_weight * size + offset

    def training_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        loss = self._loss(batch)
        self.log("train/loss", loss, prog_bar=True, on_step=False, on_epoch=True,
                 batch_size=len(batch["image"]), sync_dist=True)  # fmt: skip
        return loss

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        loss = self._loss(batch)
        self.log(
            "val/loss", loss, prog_bar=True, on_epoch=True, batch_size=len(batch["image"]), sync_dist=True
        )
        return loss

    def configure_optimizers(self):
        return lightning_optimizers(self.net.parameters(), self.hparams.optimizer, self.hparams.scheduler)
