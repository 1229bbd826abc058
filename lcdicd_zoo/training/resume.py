"""Resuming a killed fit where it stopped, with the weights an uninterrupted fit would have given.

Lightning's ``last.ckpt`` restores the weights, optimiser, LR schedule and epoch counter. What it does
not restore is the global random state that the next epoch's shuffle draws from (the DataLoader draws
its base seed and its permutation from torch's generator), so :class:`RandomStateCheckpoint` saves the
torch, NumPy and Python random states in the checkpoint and puts them back at the start of the first
resumed epoch, after everything that may draw while a Trainer starts up.
"""

from __future__ import annotations

import logging
import random
from pathlib import Path
from typing import Any

import lightning as L
import numpy as np
import torch
from lightning.pytorch.callbacks import Callback

log = logging.getLogger(__name__)

LAST = "last.ckpt"


def last_checkpoint(folder: Path | None) -> Path | None:
    """``folder/last.ckpt`` when a previous (killed) fit left one there."""
    if folder is None:
        return None
    path = Path(folder) / LAST
    return path if path.is_file() else None


class RandomStateCheckpoint(Callback):
    """Saves the global random states with every checkpoint; restores them when a fit resumes."""

    def __init__(self) -> None:
        self._pending: dict[str, Any] | None = None

    def state_dict(self) -> dict[str, Any]:
        name, keys, pos, has_gauss, gauss = np.random.get_state()  # noqa: NPY002 - the global state
        return {  # plain tensors and Python values: loadable with weights_only
            "torch": torch.get_rng_state(),
            "numpy": [name, torch.from_numpy(np.asarray(keys, dtype=np.int64)), pos, has_gauss, gauss],
            "python": random.getstate(),
        }

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        self._pending = dict(state_dict)

    def on_train_epoch_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if self._pending is None:
            return
        torch.set_rng_state(self._pending["torch"])
        name, keys, pos, has_gauss, gauss = self._pending["numpy"]
        state = (name, np.asarray(keys, dtype=np.uint32), pos, has_gauss, gauss)
        np.random.set_state(state)  # noqa: NPY002 - the global state the fit draws from
        random.setstate(self._pending["python"])
        self._pending = None
