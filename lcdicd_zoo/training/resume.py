"""Resuming a killed fit where it stopped, with the weights an uninterrupted fit would have given.

The Trainer saves ``resume.ckpt`` at the end of every training epoch (Lightning's ``last.ckpt`` is
only written with a new best one); resuming from it (``ckpt_path``) restores the weights, optimiser,
LR schedule and epoch counter. What it does not restore is the random state the next epoch's shuffle
draws from (the DataLoader draws its base seed and its permutation from torch's global generator, or
from its own ``generator``), so :class:`RandomStateCheckpoint` saves the torch, NumPy and Python
random states and the loader's generator in the checkpoint, and puts them back when Lightning
restores it, before the first resumed epoch's iterator is created.

Nothing in a checkpoint can run code when it is read back (docs/architecture.md §4): every checkpoint
holds tensors and plain Python values only (:class:`PlainCheckpoint` drops the module's
hyperparameters, which hold the optimiser's ``_partial_`` target and are not needed to resume), and a
``resume.ckpt`` is read with ``weights_only=True`` before the fit is handed it; one that does not load
so (a planted pickle, a truncated file, one written by an older version) is refused by name.
"""

from __future__ import annotations

import logging
import random
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from lightning.pytorch.callbacks import Callback

from lcdicd_zoo.errors import UserError, load_refusal

log = logging.getLogger(__name__)

RESUME = "resume.ckpt"


def resume_checkpoint(folder: Path | None) -> Path | None:
    """``folder/resume.ckpt`` when a previous (killed) fit left one there, checked to load with
    ``weights_only=True`` (:func:`check_plain`)."""
    if folder is None:
        return None
    path = Path(folder) / RESUME
    if not path.is_file():
        return None
    check_plain(path, "resume checkpoint")
    return path


def check_plain(path: Path, what: str) -> None:
    """Refuse ``path`` unless it loads with ``weights_only=True`` (tensors and plain values: no code)."""
    try:
        torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any file that does not load so is refused the same way
        raise UserError(
            f"{path}: refused as a {what}: {load_refusal(exc)}; delete it to train from the start"
        ) from None


class PlainCheckpoint(Callback):
    """Keeps every checkpoint loadable with ``weights_only=True``: drops the module's hyperparameters
    (Lightning stores ``save_hyperparameters()`` there, here the optimiser's and scheduler's
    ``_partial_`` targets: pickled classes), which resuming a fit does not read."""

    def on_save_checkpoint(self, trainer, pl_module, checkpoint: dict[str, Any]) -> None:  # noqa: ANN001
        for key in (pl_module.CHECKPOINT_HYPER_PARAMS_KEY, pl_module.CHECKPOINT_HYPER_PARAMS_NAME,
                    pl_module.CHECKPOINT_HYPER_PARAMS_TYPE):  # fmt: skip
            checkpoint.pop(key, None)


class RandomStateCheckpoint(Callback):
    """Saves the random states a fit draws from with every checkpoint; restores them when it resumes.

    ``generators``: the fit's own generators besides the global ones (a DataLoader's ``generator``).
    """

    def __init__(self, generators: Sequence[torch.Generator] = ()) -> None:
        self.generators = list(generators)

    def state_dict(self) -> dict[str, Any]:
        name, keys, pos, has_gauss, gauss = np.random.get_state()  # noqa: NPY002 - the global state
        return {  # plain tensors and Python values: loadable with weights_only
            "torch": torch.get_rng_state(),
            "numpy": [name, torch.from_numpy(np.asarray(keys, dtype=np.int64)), pos, has_gauss, gauss],
            "python": random.getstate(),
            "generators": [g.get_state() for g in self.generators],
        }

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        """Put the saved states back now: Lightning restores callbacks after the module is built and
        before the fit loop creates the first resumed epoch's iterator (which draws the shuffle)."""
        torch.set_rng_state(state_dict["torch"])
        name, keys, pos, has_gauss, gauss = state_dict["numpy"]
        state = (name, np.asarray(keys, dtype=np.uint32), pos, has_gauss, gauss)
        np.random.set_state(state)  # noqa: NPY002 - the global state the fit draws from
        random.setstate(state_dict["python"])
        saved = state_dict.get("generators", [])
        if len(saved) != len(self.generators):
            raise ValueError(
                f"the checkpoint holds {len(saved)} generator states, the fit has {len(self.generators)}"
            )
        for gen, gen_state in zip(self.generators, saved, strict=True):
            gen.set_state(gen_state)
