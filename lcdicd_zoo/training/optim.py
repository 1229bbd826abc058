"""The ``configure_optimizers`` answer every LightningModule of the package gives."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import torch


def lightning_optimizers(
    params: Iterable[torch.nn.Parameter],
    optimizer: Callable[..., torch.optim.Optimizer],
    scheduler: Callable[..., Any] | None,
    interval: str = "epoch",
) -> Any:
    """``optimizer(params=...)`` (a ``_partial_`` config), and ``scheduler(optimizer=...)`` when given,
    stepped per ``epoch`` or per ``step``, in the form Lightning's ``configure_optimizers`` returns."""
    opt = optimizer(params=params)
    if scheduler is None:
        return opt
    sched = scheduler(optimizer=opt)
    if interval == "epoch":
        return {"optimizer": opt, "lr_scheduler": sched}
    return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}
