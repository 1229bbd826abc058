"""Helpers shared by tests: Hydra compose on the project's configs, the CLI run in-process."""

from __future__ import annotations

import contextlib
import io
import sys
from pathlib import Path

import pytest
from hydra import compose as hydra_compose
from hydra import initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig

from lcdicd_zoo.cli import config_dir, main


def compose(
    config_name: str, overrides: list[str] | None = None, return_hydra_config: bool = False
) -> DictConfig:
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        return hydra_compose(config_name, overrides=overrides or [], return_hydra_config=return_hydra_config)


def run_cli(
    args: list[str], cwd: Path, monkeypatch: pytest.MonkeyPatch, cache: Path | None = None
) -> tuple[int, str]:
    """``python -m lcdicd_zoo *args`` in-process from ``cwd`` (with ``LCDICD_ZOO_CACHE=cache`` when
    given): (exit status, stdout + stderr)."""
    monkeypatch.chdir(cwd)
    if cache is not None:
        monkeypatch.setenv("LCDICD_ZOO_CACHE", str(cache))
    monkeypatch.setattr(sys, "argv", ["lcdicd_zoo"])
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        try:
            main(args)
            code = 0
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
    return code, out.getvalue()
