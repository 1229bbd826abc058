"""The package's layer contracts (pyproject.toml, ``[tool.importlinter]``) hold: a wrong import fails CI."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

LINT = (
    "import sys; from importlinter.cli import lint_imports; "
    "sys.exit(lint_imports(config_filename=sys.argv[1], no_cache=True))"
)


def _lint(root: Path, config: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", LINT, str(config)],
        cwd=root,
        env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_layer_contracts_are_kept() -> None:
    pytest.importorskip("importlinter")
    r = _lint(ROOT, ROOT / "pyproject.toml")
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
    assert "0 broken" in r.stdout


def test_an_import_that_runs_back_up_breaks_them(tmp_path: Path) -> None:
    """A copy of the package where a pure part imports a model: the layers contract must fail."""
    pytest.importorskip("importlinter")
    import shutil

    shutil.copytree(
        ROOT / "lcdicd_zoo", tmp_path / "lcdicd_zoo", ignore=shutil.ignore_patterns("__pycache__")
    )
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    part = tmp_path / "lcdicd_zoo" / "fusion" / "pooling.py"
    part.write_text(part.read_text() + "\nimport lcdicd_zoo.models.lcdicd.detector  # noqa: E402, F401\n")
    r = _lint(tmp_path, tmp_path / "pyproject.toml")
    assert r.returncode != 0
    assert "lcdicd_zoo.fusion is not allowed to import lcdicd_zoo.models" in r.stdout
