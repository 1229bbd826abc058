"""One way to train: a Lightning Trainer from the ``trainer`` group and one content-keyed model cache.

:func:`~lcdicd_zoo.training.cached_fit.find_or_fit` is the only path from a model config to trained
weights, used by ``train`` and by ``eval`` alike (docs/architecture.md §4).
"""

from lcdicd_zoo.training.cached_fit import Trainable, cache_entry, find_or_fit, fit_and_publish
from lcdicd_zoo.training.context import run_context
from lcdicd_zoo.training.trainer import build_trainer, fit

__all__ = [
    "Trainable",
    "build_trainer",
    "cache_entry",
    "find_or_fit",
    "fit",
    "fit_and_publish",
    "run_context",
]
