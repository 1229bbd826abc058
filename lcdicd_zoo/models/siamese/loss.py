"""The change-mask loss: binary cross-entropy (or focal) plus soft Dice, on logits.

``bce`` weight times BCE (``gamma = 0``) or the focal loss ``-(1 - p_t)^gamma log p_t`` (Lin et al.
2017; ``gamma > 0``), averaged over pixels; plus ``dice`` weight times the soft Dice loss
``1 - (2 sum(p y) + eps) / (sum(p) + sum(y) + eps)`` over the whole batch (p = sigmoid of the logits),
which keeps the rare changed pixels from drowning in the unchanged ones.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from lcdicd_zoo.markers import Positive, Weight


class ChangeLoss(nn.Module):
    def __init__(
        self, bce: Weight = 1.0, dice: Weight = 1.0, gamma: Weight = 0.0, eps: Positive = 1.0
    ) -> None:
        super().__init__()
        if bce < 0 or dice < 0 or bce + dice <= 0 or gamma < 0 or eps <= 0:
            raise ValueError(
                f"need bce, dice >= 0 (not both 0), gamma >= 0, eps > 0; got {bce}, {dice}, {gamma}, {eps}"
            )
        self.bce, self.dice, self.gamma, self.eps = float(bce), float(dice), float(gamma), float(eps)

    def forward(self, logits: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """``logits`` and ``target`` (float 0/1) of one shape -> the scalar loss."""
        target = target.to(logits.dtype)
        loss = logits.new_zeros(())
        if self.bce:
            ce = F.binary_cross_entropy_with_logits(logits, target, reduction="none")
            if self.gamma:
                p_t = torch.exp(-ce)  # the probability of the true class
                ce = (1 - p_t) ** self.gamma * ce
            loss = loss + self.bce * ce.mean()
        if self.dice:
            p = torch.sigmoid(logits)
            dice = (2 * (p * target).sum() + self.eps) / (p.sum() + target.sum() + self.eps)
            loss = loss + self.dice * (1 - dice)
        return loss
