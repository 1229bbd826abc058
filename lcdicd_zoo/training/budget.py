"""A model's training budget as the Trainer runs it: epochs, optimiser steps, or until the loss settles.

``Budget.kind``:

- ``epochs``: ``epochs`` passes over the training set (a set of n images and batch size b gets
  ``epochs * ceil(n / b)`` optimiser steps); the LR schedule is stepped once per epoch over ``epochs``.
- ``steps``: exactly ``steps`` optimiser steps, however many epochs (or part of one) they take, so a
  model trained on 44 images and one trained on 440 get the same number of updates; the schedule is
  stepped once per optimiser step over ``steps``.
- ``converge``: at most ``steps`` optimiser steps, stopped earlier by :class:`Plateau` on the training
  loss: the mean loss of each window of ``window`` steps is compared with the best window so far; a
  window improves when its mean is below ``(1 - min_delta) * best``; after ``patience`` windows in a
  row without improvement the fit stops (at a multiple of ``window`` steps). The schedule is stepped
  per step over the cap ``steps``.
"""

from __future__ import annotations

import typing
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Annotated, Any, Literal

import lightning as L
import torch

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.markers import Count, Epochs, Max, Min, PositiveInt

Kind = Literal["epochs", "steps", "converge"]
KINDS = typing.get_args(Kind)


@dataclass(frozen=True)
class Budget:
    """A training budget: whole epochs, optimiser steps, or until the validation loss converges (a config
    node of these keys: ``ae_baseline.budget``; the keys are what preflight checks)."""

    kind: Kind = "epochs"
    epochs: Epochs = 12
    steps: Count = 300
    patience: PositiveInt = 3
    window: PositiveInt = 10
    min_delta: Annotated[float, Min(0), Max(1, open=True)] = 0.01

    @classmethod
    def of(cls, cfg: Mapping[str, Any], key: str) -> Budget:
        budget = cls(**{k: cfg[k] for k in cls.__dataclass_fields__ if k in cfg})
        if budget.kind not in KINDS:
            raise ConfigError(f"{key}.kind must be one of {KINDS}, got {budget.kind!r}")
        return budget

    @property
    def interval(self) -> str:
        """How often the LR schedule steps: ``epoch`` (kind=epochs) or ``step``."""
        return "epoch" if self.kind == "epochs" else "step"

    @property
    def horizon(self) -> int:
        """The schedule's length in its own interval (CosineAnnealingLR's ``T_max``)."""
        return int(self.epochs) if self.kind == "epochs" else int(self.steps)

    def max_epochs(self, steps_per_epoch: int) -> int:
        """The Trainer's ``max_epochs`` for a training set of ``steps_per_epoch`` batches: ``epochs``, or
        the epochs ``steps`` take (the last one cut short by :class:`StepCap`).

        Not Lightning's ``max_steps``: a fit resumed from an epoch-end checkpoint under ``max_steps``
        redoes part of the interrupted epoch's batch count and drifts from the uninterrupted fit
        (Lightning 2.6), so the step cap is a callback that stops the fit like early stopping does."""
        if self.kind == "epochs":
            return int(self.epochs)
        return -(-int(self.steps) // max(1, int(steps_per_epoch)))

    def callbacks(self) -> list[L.Callback]:
        """The stopping rules: the step cap (steps, converge) and the plateau rule (converge)."""
        if self.kind == "epochs":
            return []
        cap: list[L.Callback] = [StepCap(int(self.steps))]
        if self.kind == "steps":
            return cap
        return [*cap, ConvergenceStop(Plateau(int(self.patience), int(self.window), float(self.min_delta)))]

    def key(self) -> dict[str, Any]:
        """What the weights depend on: only the keys this kind reads (a cache key's part)."""
        used = {"epochs": ("kind", "epochs"), "steps": ("kind", "steps")}.get(self.kind, tuple(asdict(self)))
        return {k: v for k, v in asdict(self).items() if k in used}


class Plateau:
    """The ``converge`` stopping rule on a sequence of per-step losses (pure: no Lightning, no torch)."""

    def __init__(self, patience: int, window: int, min_delta: float) -> None:
        if patience < 1 or window < 1 or min_delta < 0:
            raise ValueError(f"patience {patience}, window {window} must be >= 1; min_delta {min_delta} >= 0")
        self.patience, self.window, self.min_delta = patience, window, min_delta
        self.total, self.count, self.best, self.bad, self.stopped_at = 0.0, 0, None, 0, None
        self.steps = 0

    def update(self, loss: float) -> bool:
        """Add one step's loss; True when the fit should stop after this step."""
        self.steps += 1
        self.total += float(loss)
        self.count += 1
        if self.count < self.window:
            return self.stopped_at is not None
        mean, self.total, self.count = self.total / self.window, 0.0, 0
        if self.best is None or mean < (1.0 - self.min_delta) * self.best:
            self.best, self.bad = mean, 0
        else:
            self.bad += 1
        if self.bad >= self.patience and self.stopped_at is None:
            self.stopped_at = self.steps
        return self.stopped_at is not None

    def state_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("total", "count", "best", "bad", "stopped_at", "steps")}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        for k, v in state.items():
            setattr(self, k, v)


class StepCap(L.Callback):
    """Stops the fit after exactly ``steps`` optimiser steps (``trainer.global_step``)."""

    def __init__(self, steps: int) -> None:
        self.steps = steps

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if trainer.global_step >= self.steps:  # resumed from the end: nothing left to train
            trainer.should_stop = True

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        if trainer.global_step >= self.steps:
            trainer.should_stop = True


class ConvergenceStop(L.Callback):
    """Feeds each training step's loss to a :class:`Plateau` and stops the fit when it says so.

    Its state goes into every checkpoint, so a resumed fit stops where an uninterrupted one would (and a
    fit resumed from its stopped end trains nothing more)."""

    def __init__(self, rule: Plateau) -> None:
        self.rule = rule

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if self.rule.stopped_at is not None:
            trainer.should_stop = True

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        loss = outputs["loss"] if isinstance(outputs, Mapping) else outputs
        if self.rule.update(float(torch.as_tensor(loss).detach())):
            trainer.should_stop = True

    def state_dict(self) -> dict[str, Any]:
        return self.rule.state_dict()

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        self.rule.load_state_dict(state_dict)
