"""The one helper that builds a command's :class:`~lcdicd_zoo.context.RunContext` from its config."""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from lcdicd_zoo.configs import to_plain
from lcdicd_zoo.context import RunContext
from lcdicd_zoo.training.cached_fit import find_or_fit


def run_context(
    cfg: DictConfig, work_dir: Path | None = None, train_missing_key: str = "eval.train_missing"
) -> RunContext:
    """Seed, device, artefact folder, whether and how to train what is missing, the cache root and how a
    damaged entry is met, read from ``cfg``; ``fit_or_load`` is :func:`find_or_fit`.

    A key the command's config lacks keeps the context's default: ``eval.device`` (``cpu``; ``train``
    places its fit by ``trainer.accelerator``), ``train_missing_key`` (true: ``train`` trains),
    ``eval.progress`` (true) and ``cache_on_mismatch`` (``rebuild``).
    """
    return RunContext(
        seed=int(cfg.seed),
        device=str(OmegaConf.select(cfg, "eval.device", default="cpu")),
        work_dir=work_dir,
        train_missing=bool(OmegaConf.select(cfg, train_missing_key, default=True)),
        train_missing_key=train_missing_key,
        progress=bool(OmegaConf.select(cfg, "eval.progress", default=True)),
        trainer=to_plain(cfg.trainer),
        cache_dir=cfg.cache_dir,
        on_mismatch=str(OmegaConf.select(cfg, "cache_on_mismatch", default="rebuild")),
        fit_or_load=find_or_fit,
    )
