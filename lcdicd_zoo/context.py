"""What a component may use besides its own config when it is prepared or trained: one run's context.

It sits below every other layer, so a learned part (a feature, a proposal network) in ``features/``,
``proposals/`` or ``retrieval/`` reaches its trained weights through it, never through ``training/``
or ``models/`` above it: the component holds its trainable (the nested ``model:`` node of its YAML,
built by Hydra) typed as :class:`LearnedWeights`, and calls :meth:`RunContext.weights`
(docs/architecture.md §4).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol


class Trainable(Protocol):
    """What the model cache needs of a trainable model (``conf/model/<name>.yaml`` builds one).

    A model may also define ``check_data(bench)``, raising a :class:`~lcdicd_zoo.errors.UserError` when
    the benchmark lacks what it learns from: ``train`` calls it before it writes anything."""

    name: str  # the model's config name: its cache folder and ``train model=<name>``
    checkpoint: str | None  # an exported folder (with manifest.json) to use instead of the cache

    def key(self, bench: Any, context: RunContext) -> dict[str, Any]:
        """Everything the weights depend on besides the benchmark, the seed and the Trainer (JSON-able)."""
        ...

    def fit(
        self, bench: Any, context: RunContext, out: Path, run_dir: Path, checkpoints: Path
    ) -> dict[str, Any] | None:
        """Train, seeded from ``context.seed``; write the exported files into ``out``; return the
        manifest's fields, or None when there is nothing to publish (``fast_dev_run``, or a DDP rank
        other than 0). Logs go under ``run_dir``; Lightning checkpoints under ``checkpoints``, where a
        fit finds the ``last.ckpt`` of a killed run and resumes from it."""
        ...


class LearnedWeights(Trainable, Protocol):
    """A trainable whose exported folder a component loads: its weights file and what it holds."""

    def weights_file(self, folder: Path) -> Path:
        """The file of ``folder`` (a cache entry or a given ``checkpoint``) that holds the weights."""
        ...

    def load(self, folder: Path) -> Any:
        """What ``folder`` holds, ready to use (a network in eval mode, a vocabulary)."""
        ...


@dataclass
class RunContext:
    """Seed, device, where to write, and how to train what a component finds missing.

    ``trainer`` holds the Lightning Trainer settings (the ``trainer`` config group, plain) for models
    that must be trained first; ``cache_dir`` is the cache root for models and map features (None:
    ``$LCDICD_ZOO_CACHE`` or ``~/.cache/lcdicd_zoo``). ``lcdicd_zoo.training.run_context`` builds one
    from a command's config, with ``fit_or_load`` set.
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
    #: ``(model, bench, context) -> folder``: the given checkpoint, the cache entry, or a fit now
    #: (``training.find_or_fit``, which ``training.run_context`` installs; None: nothing can be loaded)
    fit_or_load: Callable[[Trainable, Any, RunContext], Path] | None = field(default=None, repr=False)

    def weights(self, model: Trainable, bench: Any) -> Path:
        """The folder of ``model`` trained on ``bench`` (``fit_or_load``): what a learned part loads."""
        if self.fit_or_load is None:
            raise RuntimeError(
                f"{model.name}: this RunContext cannot find or fit weights (fit_or_load is None); build it "
                "with lcdicd_zoo.training.run_context, or pass fit_or_load=lcdicd_zoo.training.find_or_fit"
            )
        return self.fit_or_load(model, bench, self)
