"""What a component may use besides its own config when it is prepared or trained: one run's context."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class RunContext:
    """Seed, device, where to write, and how to train what a component finds missing.

    ``trainer`` holds the Lightning Trainer settings (the ``trainer`` config group, plain) for models
    that must be trained first; ``cache_dir`` is the cache root for models and map features (None:
    ``$LCDICD_ZOO_CACHE`` or ``~/.cache/lcdicd_zoo``).
    """

    seed: int = 0
    device: str = "cpu"
    work_dir: Path | None = None  # where a run writes its training logs and checkpoints
    train_missing: bool = True  # train a missing model instead of failing
    train_missing_key: str = "eval.train_missing"  # the key that sets it, for the refusal's message
    progress: bool = True  # progress bars of long loops (``eval.progress``)
    trainer: dict[str, Any] = field(default_factory=dict)
    cache_dir: str | None = None
    on_mismatch: str = "rebuild"  # a damaged cache entry: rebuild it, or refuse (``cache_on_mismatch``)
    #: filled while preparing: each trained model used (cached or trained now) -> the seconds its fit
    #: took when it was trained (its manifest's ``fit_seconds``; None when the entry does not record it)
    trained: dict[str, float | None] = field(default_factory=dict)
