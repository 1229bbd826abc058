"""Conditions on config values that name files, folders and devices (schema :class:`Rule` markers)."""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

from lcdicd_zoo.markers import Rule

ANNOTATIONS_FILE = "annotations.json"


def _creatable(value: str | None) -> str | None:
    """A folder that exists or can be created, and written: no file at its place or at any of its
    parents', and the nearest existing one takes a new folder (tried: a probe folder made and removed,
    which also catches read-only file systems and folders such as /proc where nothing can be made)."""
    if value is None:
        return None
    path = Path(value).expanduser()
    if path.exists() and not path.is_dir():
        return f"{path} is a file, not a folder"
    for folder in (path, *path.parents):
        if folder.exists():
            if not folder.is_dir():
                return f"{path} cannot be created: {folder} is a file"
            return _writable(path, folder)
    return None


def _writable(path: Path, folder: Path) -> str | None:
    try:
        probe = tempfile.mkdtemp(prefix=".lcdicd_zoo-probe-", dir=folder)
    except OSError as exc:
        where = "" if folder == path else f": {folder}"
        return f"{path} cannot be written{where}: {exc.strerror or type(exc).__name__}"
    os.rmdir(probe)
    return None


def _benchmark_folder(value: str) -> str | None:
    path = Path(value).expanduser()
    if value in ("", "???"):
        return "required: data=folder needs data.root=/path/to/benchmark (a folder with annotations.json)"
    if not path.exists():
        return f"no folder {path}"
    if not path.is_dir():
        return f"{path} is a file; expected the benchmark folder holding {ANNOTATIONS_FILE}"
    if not (path / ANNOTATIONS_FILE).is_file():
        return f"{path} holds no {ANNOTATIONS_FILE} (not a format-v1 benchmark folder)"
    return None


def _exported_model(value: str | None) -> str | None:
    """An exported folder, or a benchmark to transfer from (a folder, or a cached benchmark's name
    under the default cache: ``training.cached_fit.named_benchmark_folder``)."""
    if value is None:
        return None
    path = Path(value).expanduser()
    if (path / "manifest.json").is_file() or (path / "annotations.json").is_file():
        return None
    if path.is_dir():
        return (
            f"{path} holds no manifest.json (not an exported model) and no annotations.json (not a benchmark)"
        )
    from lcdicd_zoo.errors import UserError
    from lcdicd_zoo.store.keys import cache_root
    from lcdicd_zoo.training.cached_fit import named_benchmark_folder

    try:
        named_benchmark_folder(value, "", cache_root(None))
    except UserError as exc:
        return str(exc).split(": ", 1)[1]
    return None


def _benchmark_source(value: str | None) -> str | None:
    """``train_data``: a benchmark folder, or a cached benchmark's name under the default cache."""
    if value is None or (Path(value).expanduser() / "annotations.json").is_file():
        return None
    from lcdicd_zoo.errors import UserError
    from lcdicd_zoo.store.keys import cache_root
    from lcdicd_zoo.training.cached_fit import named_benchmark_folder

    try:
        named_benchmark_folder(value, "", cache_root(None), what="benchmark folder")
    except UserError as exc:
        return str(exc).split(": ", 1)[1]
    return None


DEVICE = re.compile(r"cpu|mps|cuda(:\d+)?")


def _device_format(value: str) -> str | None:
    return None if DEVICE.fullmatch(value) else "unknown device"


def _device_available(value: str) -> str | None:
    if value == "cpu":
        return None
    import torch

    if value == "mps":
        backend = getattr(torch.backends, "mps", None)
        ok = backend is not None and backend.is_available()
        return None if ok else "'mps' is not available on this machine; use cpu"
    if not torch.cuda.is_available():
        return f"'{value}' needs a CUDA GPU, and torch.cuda.is_available() is False on this machine; use cpu"
    index = int(value.split(":")[1]) if ":" in value else 0
    count = torch.cuda.device_count()
    return None if index < count else f"'{value}': this machine has {count} CUDA device(s)"


ACCELERATORS = ("cpu", "gpu", "cuda", "mps", "tpu", "auto")


def _accelerator_available(value: str) -> str | None:
    if value in ("gpu", "cuda"):
        problem = _device_available("cuda")
        return problem.replace("'cuda'", f"'{value}'", 1) if problem else None
    if value == "mps":
        return _device_available("mps")
    return None


def required(example: str) -> Rule:
    """A key with no default (``???``): refused with one line saying what to set."""
    return Rule(lambda v: f"required: {example}" if v in ("", "???", None) else None)


def _existing(value: str) -> str | None:
    if value in ("", "???"):
        return None  # said by ``required``
    path = Path(value).expanduser()
    return None if path.exists() else f"no file or folder {path}"


def _existing_folder(value: str) -> str | None:
    if value in ("", "???"):
        return None
    path = Path(value).expanduser()
    if not path.exists():
        return f"no folder {path}"
    return None if path.is_dir() else f"{path} is a file, not a folder"


#: a file or folder that exists (``predict``'s ``query``)
EXISTING = Rule(_existing)
#: a folder that exists (``predict``'s ``map``, ``convert.src``, ``zoo.root``)
EXISTING_FOLDER = Rule(_existing_folder)
#: a folder written by the run (exists as a folder, or can be created)
WRITABLE_DIR = Rule(_creatable)
#: ``data.root``: an existing folder with annotations.json
BENCHMARK_DIR = Rule(_benchmark_folder)
#: ``<model>.checkpoint``: a folder exported by ``train``
EXPORTED_MODEL = Rule(_exported_model)
#: ``train_data``: a benchmark to train the learned parts on
BENCHMARK_SOURCE = Rule(_benchmark_source)
DEVICE_NAME = Rule(_device_format, what="cpu, cuda, cuda:<index> or mps")
DEVICE_AVAILABLE = Rule(_device_available)
ACCELERATOR_AVAILABLE = Rule(_accelerator_available)
