"""The one train path: a model config's fit, keyed by content, published atomically, found again.

A trainable model is any object with the :class:`Trainable` shape, built by ``hydra.utils.instantiate``
from ``conf/model/<name>.yaml``. ``train model=<name>`` calls :func:`fit_and_publish`; everything that
needs trained weights at eval time calls :func:`find_or_fit` with the same object, so both agree on
the cache entry: ``<cache>/models/<name>/<key>/`` where the key hashes the benchmark's content, the
model's own :meth:`Trainable.key`, the weight-changing Trainer settings and the seed.
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path
from typing import Any, Protocol

from lightning.pytorch.utilities import rank_zero_only

from lcdicd_zoo.context import RunContext
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.training.cache import (
    CacheEntry,
    benchmark_fingerprint,
    cache_root,
    config_key,
    publish,
    read_manifest,
)

log = logging.getLogger(__name__)

#: Trainer keys that change how a run looks, never the weights it produces (not part of cache keys)
DISPLAY_KEYS = ("enable_progress_bar", "enable_model_summary", "log_every_n_steps")


class Trainable(Protocol):
    """What the model cache needs of a trainable model (``conf/model/<name>.yaml`` builds one)."""

    name: str  # the model's config name: its cache folder and ``train model=<name>``
    checkpoint: str | None  # an exported folder (with manifest.json) to use instead of the cache

    def key(self, bench: Benchmark, context: RunContext) -> dict[str, Any]:
        """Everything the weights depend on besides the benchmark, the seed and the Trainer (JSON-able)."""
        ...

    def fit(self, bench: Benchmark, context: RunContext, out: Path, run_dir: Path) -> dict[str, Any] | None:
        """Train, seeded from ``context.seed``; write the exported files into ``out``; return the
        manifest's fields, or None when there is nothing to publish (``fast_dev_run``, or a DDP rank
        other than 0). Logs and Lightning checkpoints go under ``run_dir``."""
        ...


def cache_entry(model: Trainable, bench: Benchmark, context: RunContext) -> CacheEntry:
    trainer = {k: v for k, v in sorted(context.trainer.items()) if k not in DISPLAY_KEYS}
    payload = {
        "model": model.name,
        "benchmark": benchmark_fingerprint(bench),
        "seed": int(context.seed),
        "trainer": trainer,
        **model.key(bench, context),
    }
    return CacheEntry(cache_root(context.cache_dir) / "models" / model.name / config_key(payload), payload)


def fit_and_publish(model: Trainable, bench: Benchmark, context: RunContext, run_dir: Path) -> Path | None:
    """Fit ``model`` now and publish it as its cache entry: the entry's folder, or None (none)."""
    entry = cache_entry(model, bench, context)
    tmp = entry.folder.with_name(entry.folder.name + ".tmp")
    is_zero = rank_zero_only.rank == 0  # under DDP every rank fits; only rank 0 writes the export
    if is_zero:
        shutil.rmtree(tmp, ignore_errors=True)
    manifest = model.fit(bench, context, tmp, run_dir)
    if manifest is None or not is_zero:
        if is_zero:
            log.info("%s: nothing exported (trainer.fast_dev_run)", model.name)
            shutil.rmtree(tmp, ignore_errors=True)
        return None
    publish(
        tmp,
        entry.folder,
        {"model": model.name, "key": entry.payload, **manifest, "run_dir": str(run_dir)},
        run_dir,
    )
    log.info("%s: exported to %s", model.name, entry.folder)
    return entry.folder


def find_or_fit(model: Trainable, bench: Benchmark, context: RunContext) -> Path:
    """The folder of ``model`` trained on ``bench``: its ``checkpoint``, the cache, or trained now."""
    if model.checkpoint:
        folder = Path(model.checkpoint).expanduser()
        if read_manifest(folder) is None:
            raise UserError(
                f"{model.name}.checkpoint={folder}: no manifest.json there (not an exported model)"
            )
        return folder
    entry = cache_entry(model, bench, context)
    if read_manifest(entry.folder) is not None:
        return entry.folder
    if not context.train_missing:
        raise UserError(
            f"no {model.name} trained for this benchmark and config (looked in {entry.folder}); run "
            f"`python -m lcdicd_zoo train model={model.name}` with the same data and {model.name}.* "
            "overrides, "
            "or allow eval.train_missing=true"
        )
    log.info(
        "%s: not trained for this benchmark and config yet; training it now (cached in %s)",
        model.name,
        entry.folder,
    )
    run_dir = (context.work_dir or Path("lcdicd_training")) / model.name
    folder = fit_and_publish(model, bench, context, run_dir)
    if folder is None:
        raise UserError(
            f"{model.name}: trainer.fast_dev_run=true trains no usable model; eval needs a real one"
        )
    return folder
