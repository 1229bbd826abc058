"""The CLI as a user runs it: subprocesses of ``python -m lcdicd_zoo``."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lcdicd_zoo.cli import COMMANDS
from lcdicd_zoo.data.format_v1 import load_benchmark


def run_cli(*args: str, cwd: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    full_env = {**os.environ, **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", *args],
        cwd=cwd,
        env=full_env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_help_lists_every_command(tmp_path: Path) -> None:
    r = run_cli("--help", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    for name, cmd in COMMANDS.items():
        assert f"  {name}" in r.stdout and cmd.help in r.stdout


def test_no_command_prints_usage_and_fails(tmp_path: Path) -> None:
    r = run_cli(cwd=tmp_path)
    assert r.returncode == 2 and "usage:" in r.stdout


def test_unknown_command(tmp_path: Path) -> None:
    r = run_cli("trian", cwd=tmp_path)
    assert r.returncode == 2
    assert "unknown command 'trian'" in r.stderr and "Traceback" not in r.stderr


def test_bad_override_is_a_clear_error(tmp_path: Path) -> None:
    r = run_cli("benchmark", "data=folder", "no_such_key=3", cwd=tmp_path)
    assert r.returncode != 0
    assert "Could not override 'no_such_key'" in r.stderr and "Traceback" not in r.stderr


def test_bad_group_choice_with_help_is_a_clear_error(tmp_path: Path) -> None:
    r = run_cli("benchmark", "data=nope", "--help", cwd=tmp_path)
    assert r.returncode == 2
    assert "Could not find 'data/nope'" in r.stderr and "Traceback" not in r.stderr


def test_cfg_job_prints_config(tmp_path: Path) -> None:
    r = run_cli("benchmark", "data=folder", "data.root=/x", "--cfg", "job", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "kind: folder" in r.stdout and "root: /x" in r.stdout


def test_benchmark_on_folder_writes_summary_preview_and_export(small_benchmark: Path, tmp_path: Path) -> None:
    out, export = tmp_path / "run", tmp_path / "export"
    r = run_cli(
        "benchmark",
        "data=folder",
        f"data.root={small_benchmark}",
        f"data.export_dir={export}",
        f"hydra.run.dir={out}",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    assert "Changed objects per category and change kind" in r.stdout
    assert (out / "preview.png").stat().st_size > 0
    summary = json.loads((out / "summary.json").read_text())
    objects = next(t for t in summary["tables"] if t["title"].startswith("Changed objects"))
    assert objects["rows"][-1] == ["all", 1, 1, 1, 3]
    assert load_benchmark(export) == load_benchmark(small_benchmark)


def test_benchmark_bad_folder_is_a_clear_error(tmp_path: Path) -> None:
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "annotations.json").write_text('{"info": {"version": "1"}, "images": [{"id": 1}]}')
    r = run_cli(
        "benchmark",
        "data=folder",
        f"data.root={tmp_path / 'bad'}",
        f"hydra.run.dir={tmp_path / 'o'}",
        cwd=tmp_path,
    )
    assert r.returncode == 2
    assert "images[0] (id=1), field 'file_name': missing key" in r.stderr and "Traceback" not in r.stderr


def test_folder_without_root_names_the_override(tmp_path: Path) -> None:
    r = run_cli("benchmark", "data=folder", f"hydra.run.dir={tmp_path / 'o'}", cwd=tmp_path)
    assert r.returncode != 0 and "data.root" in r.stderr


@pytest.mark.parametrize("multirun", [False, True])
def test_benchmark_tiny_synthetic(tmp_path: Path, multirun: bool) -> None:
    """The tiny preset end to end, generated into a private cache; the second run reuses it."""
    env = {"LCDICD_ZOO_CACHE": str(tmp_path / "cache")}
    if multirun:
        args = [
            "benchmark",
            "-m",
            "data=synthetic_tiny",
            "preview.n_queries=2,3",
            f"hydra.sweep.dir={tmp_path / 'm'}",
        ]
        r = run_cli(*args, cwd=tmp_path, env=env)
        assert r.returncode == 0, r.stderr
        assert (tmp_path / "m" / "0" / "preview.png").is_file() and (
            tmp_path / "m" / "1" / "preview.png"
        ).is_file()
        return
    r = run_cli("benchmark", "data=synthetic_tiny", f"hydra.run.dir={tmp_path / 'a'}", cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr
    assert "generated in" in r.stdout
    entries = [p for p in (tmp_path / "cache" / "synthetic").iterdir() if not p.name.startswith(".")]
    assert len(entries) == 1 and entries[0].name.startswith("tiny-")
    r2 = run_cli("benchmark", "data=synthetic_tiny", f"hydra.run.dir={tmp_path / 'b'}", cwd=tmp_path, env=env)
    assert r2.returncode == 0, r2.stderr
    assert "loaded and validated in" in r2.stdout
    assert (tmp_path / "a" / "summary.md").read_text().split("\n")[4:] == (
        tmp_path / "b" / "summary.md"
    ).read_text().split("\n")[4:]


def test_an_in_process_run_leaves_no_command_in_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """``run_command`` names the command in the environment for DDP workers during the run only: a
    later ``python -m lcdicd_zoo`` (no command) of the same process's children must print usage."""
    from lcdicd_zoo.cli import COMMAND_ENV, main

    monkeypatch.delenv(COMMAND_ENV, raising=False)
    with pytest.raises(SystemExit):
        main(["eval", "eval.db_size=abc"])  # refused before any work
    assert COMMAND_ENV not in os.environ
