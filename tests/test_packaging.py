"""The wheel ships conf/ and its installed CLI finds it from any working directory."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_wheel_ships_configs_and_installed_cli_runs(tmp_path: Path) -> None:
    dist = tmp_path / "dist"
    subprocess.run(
        [sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(dist), str(ROOT)],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    (wheel,) = dist.glob("lcdicd_zoo-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "lcdicd_zoo/conf/benchmark.yaml" in names and "lcdicd_zoo/conf/data/folder.yaml" in names
    target = tmp_path / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "--no-compile",
            "--target",
            str(target),
            str(wheel),
        ],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "PYTHONPATH": str(target)}
    r = subprocess.run(
        [
            sys.executable,
            "-c",
            "import lcdicd_zoo, lcdicd_zoo.cli as c; print(lcdicd_zoo.__file__); print(c.config_dir())",
        ],
        cwd=elsewhere,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    module_file, conf = r.stdout.split()
    assert Path(module_file).is_relative_to(target) and Path(conf) == target / "lcdicd_zoo" / "conf"
    r = subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "benchmark", "data=folder", "data.root=/data", "--cfg", "job"],
        cwd=elsewhere,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert "kind: folder" in r.stdout
    r = subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "benchmark", "--info", "searchpath"],
        cwd=elsewhere,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert str(target / "lcdicd_zoo" / "conf") in r.stdout
