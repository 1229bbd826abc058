"""The one train path: a model config's fit, keyed by content, published atomically, found again.

A trainable model is any object with the :class:`Trainable` shape, built by ``hydra.utils.instantiate``
from ``conf/model/<name>.yaml``. ``train model=<name>`` calls :func:`fit_and_publish`; everything that
needs trained weights at eval time calls :func:`find_or_fit` with the same object, so both agree on
the cache entry: ``<cache>/models/<name>/<key>/`` where the key hashes the benchmark's content, the
model's own :meth:`Trainable.key`, the weight-changing Trainer settings and the seed. Both go through
:func:`lcdicd_zoo.store.obtain`: verified on load, one builder per key, resumable (§4, §9).
"""

from __future__ import annotations

import logging
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from lightning.pytorch.utilities import rank_zero_only

from lcdicd_zoo.context import RunContext, Trainable
from lcdicd_zoo.data.content import benchmark_fingerprint
from lcdicd_zoo.data.format_v1 import Benchmark
from lcdicd_zoo.errors import UserError
from lcdicd_zoo.store import obtain, read_manifest, verify_entry
from lcdicd_zoo.store.entry import DamagedManifest
from lcdicd_zoo.store.keys import CacheEntry, cache_root, config_key

log = logging.getLogger(__name__)

#: Trainer keys that change how a run looks, never the weights it produces (not part of cache keys)
DISPLAY_KEYS = ("enable_progress_bar", "enable_model_summary", "log_every_n_steps")


def cache_entry(model: Trainable, bench: Benchmark, context: RunContext) -> CacheEntry:
    """``<cache>/models/<name>/<key>/``: the key hashes the benchmark's content, the seed, the Trainer
    settings that change weights and the model's own ``key`` (docs/architecture.md §4)."""
    trainer = {k: v for k, v in sorted(context.trainer.items()) if k not in DISPLAY_KEYS}
    payload = {
        "model": model.name,
        "benchmark": benchmark_fingerprint(bench, context.cache_dir),
        "seed": int(context.seed),
        "trainer": trainer,
        **model.key(bench, context),
    }
    return CacheEntry(cache_root(context.cache_dir) / "models" / model.name / config_key(payload), payload)


def _obtain(model: Trainable, bench: Benchmark, context: RunContext, run_dir: Path, may_build) -> Path | None:
    if context.trainer.get("fast_dev_run"):  # a smoke test: nothing of it touches the cache
        with tempfile.TemporaryDirectory(prefix="lcdicd_fast_dev_run_") as tmp:
            model.fit(bench, context, Path(tmp), run_dir, Path(tmp) / "checkpoints")
        log.info("%s: nothing exported (trainer.fast_dev_run)", model.name)
        return None
    entry = cache_entry(model, bench, context)
    is_zero = rank_zero_only.rank == 0  # under DDP every rank fits; only rank 0 locks and publishes

    def build(out: Path) -> dict[str, Any] | None:
        t0 = time.perf_counter()
        manifest = model.fit(bench, context, out, run_dir, entry.partial)
        elapsed = time.perf_counter() - t0
        if is_zero and entry.partial.exists():  # a finished fit: its checkpoints go to its run folder
            if manifest is not None and not (run_dir / "checkpoints").exists():
                run_dir.mkdir(parents=True, exist_ok=True)
                shutil.move(str(entry.partial), str(run_dir / "checkpoints"))
            shutil.rmtree(entry.partial, ignore_errors=True)
        if manifest is None:  # a DDP rank other than 0
            return None
        # a model that does not time its own fit gets the whole call's seconds
        return {"model": model.name, "fit_seconds": elapsed, **manifest, "run_dir": str(run_dir)}

    return obtain(
        entry.folder,
        build,
        expected={"key": entry.payload},
        on_mismatch=context.on_mismatch,
        what=f"{model.name} model",
        may_build=may_build,
        lock=is_zero,
    )


def fit_and_publish(model: Trainable, bench: Benchmark, context: RunContext, run_dir: Path) -> Path | None:
    """``train model=<name>``: fit ``model`` and publish it as its cache entry; the entry's folder, or None
    (nothing exported). An entry that is already there and verifies is returned as it is (the key fixes
    the weights: training again would give the same ones)."""
    if context.trainer.get("fast_dev_run"):
        return _obtain(model, bench, context, run_dir, may_build=None)
    entry = cache_entry(model, bench, context)
    if rank_zero_only.rank == 0 and verify_entry(entry.folder, {"key": entry.payload}).ok:
        log.info("%s: already trained for this benchmark and config: %s", model.name, entry.folder)
        return entry.folder
    folder = _obtain(model, bench, context, run_dir, may_build=None)
    if folder is not None:
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / "exported_to.txt").write_text(f"{folder}\n", encoding="utf-8")
        log.info("%s: exported to %s", model.name, folder)
    return folder


def given_folder(model: Trainable, context: RunContext) -> Path:
    """``<model>.checkpoint``: an exported folder (its manifest verified), or another benchmark whose
    cache entry of this model, config, seed and Trainer is taken (transfer; logged): a benchmark
    folder (``annotations.json``: a converted one, a synthetic one in the cache) or the cache's name
    of a benchmark, ``synthetic/<preset>-<hash>`` (a unique prefix of it will do). Refused: a name
    that is none of these, an ambiguous prefix, a benchmark with no such entry (train it there first)."""
    value, key = str(model.checkpoint), f"{model.name}.checkpoint"
    path = Path(value).expanduser()
    if path.is_dir() and not (path / "annotations.json").is_file():
        check_given(path, key)
        return path
    source = _named_benchmark(value, key, context)
    entry = cache_entry(model, source, context)
    verdict = verify_entry(entry.folder, {"key": entry.payload})
    if not verdict.ok:
        raise UserError(
            f"{key}={value}: no {model.name} trained on {source.root} with this run's {model.name}.*, seed "
            f"and trainer ({entry.folder}: {verdict.reason}); train it there first with the same settings"
        )
    log.info("%s: transfer: the %s trained on %s (%s)", model.name, model.name, source.root, entry.folder)
    return entry.folder


def named_benchmark_folder(
    value: str, key: str, cache: Path, what: str = "exported model folder, benchmark folder"
) -> Path:
    """The folder of the benchmark ``value`` names: a folder with ``annotations.json``, else a cached
    benchmark ``<kind>/<name>`` under ``cache``, exactly or by a unique prefix of its folder name."""
    path = Path(value).expanduser()
    if path.is_dir():
        if not (path / "annotations.json").is_file():
            raise UserError(
                f"{key}={value}: neither an exported model (manifest.json) nor a benchmark folder"
            )
        return path
    if path.is_absolute() or value.startswith((".", "~")):
        raise UserError(f"{key}={value}: no folder {path}")
    parent, _, stem = value.rstrip("/").rpartition("/")
    found: list[Path] = []
    if parent and stem and (cache / parent).is_dir():
        found = sorted(p for p in (cache / parent).glob(f"{stem}*") if (p / "annotations.json").is_file())
    exact = [p for p in found if p.name == stem]
    if exact or len(found) == 1:
        return (exact or found)[0]
    if found:
        names = [f"{parent}/{p.name}" for p in found]
        raise UserError(f"{key}={value}: names {len(found)} cached benchmarks {names}; give more of the name")
    cached = sorted(
        f"{p.parent.name}/{p.name}" for p in cache.glob("*/*") if (p / "annotations.json").is_file()
    )
    raise UserError(
        f"{key}={value}: no {what} or cached benchmark of that name (cached benchmarks in {cache}: {cached})"
    )


def _named_benchmark(value: str, key: str, context: RunContext) -> Benchmark:
    from lcdicd_zoo.data.format_v1 import load_benchmark

    return load_benchmark(
        named_benchmark_folder(value, key, cache_root(context.cache_dir)), check_images=False
    )


def check_given(folder: Path, key: str) -> dict[str, Any]:
    """The manifest of a folder the user named (``<model>.checkpoint``), verified; UserError if unusable."""
    try:
        manifest = read_manifest(folder)
    except DamagedManifest as exc:
        raise UserError(f"{key}={folder}: {exc}") from exc
    if manifest is None:
        raise UserError(f"{key}={folder}: no manifest.json there (not an exported model)")
    if "files" not in manifest:
        log.warning("%s=%s: exported before file hashes were recorded; not verified", key, folder)
        return manifest
    verdict = verify_entry(folder)
    if not verdict.ok:
        raise UserError(f"{key}={folder}: damaged ({verdict.reason})")
    return manifest


def find_or_fit(model: Trainable, bench: Benchmark, context: RunContext) -> Path:
    """The folder of ``model`` trained on ``bench``: its ``checkpoint``, the cache, or trained now."""
    if model.checkpoint:
        return _record_fit(context, model.name, given_folder(model, context))
    entry = cache_entry(model, bench, context)

    def may_build(damaged: str | None) -> None:
        if not context.train_missing:
            found = f"{entry.folder} is damaged: {damaged}" if damaged else f"looked in {entry.folder}"
            raise UserError(
                f"no usable {model.name} trained for this benchmark and config ({found}); run "
                f"`python -m lcdicd_zoo train model={model.name}` with the same data and {model.name}.* "
                f"overrides, or allow {context.train_missing_key}=true"
            )
        log.info(
            "%s: not trained for this benchmark and config yet; training it now (cached in %s)",
            model.name,
            entry.folder,
        )

    run_dir = (context.work_dir or Path("lcdicd_training")) / model.name
    folder = _obtain(model, bench, context, run_dir, may_build)
    if folder is None:
        raise UserError(
            f"{model.name}: trainer.fast_dev_run=true trains no usable model; eval needs a real one"
        )
    return _record_fit(context, model.name, folder)


def _record_fit(context: RunContext, name: str, folder: Path) -> Path:
    """Note in ``context.trained`` what training ``name`` cost when it was trained (eval reports it)."""
    seconds = (read_manifest(folder) or {}).get("fit_seconds")
    context.trained[name] = None if seconds is None else float(seconds)
    return folder
