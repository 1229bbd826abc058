"""Command-line entry: ``python -m lcdicd_zoo <command> [hydra overrides]``.

``@hydra.main`` owns ``sys.argv``, so the subcommand is taken off first and everything after it is
handed to Hydra unchanged (``--cfg job``, ``--help``, ``-m`` work). The command is also put in the
environment (``LCDICD_ZOO_COMMAND``) because Lightning's DDP launcher re-runs ``python -m
lcdicd_zoo.__main__ <overrides>`` for each worker, without the subcommand.

The error contract: every failure that is the user's to fix (a :class:`~lcdicd_zoo.errors.UserError`,
a Hydra composition error) prints one line ``error: ...`` to stderr, no traceback, and exits with
status 2. The config is checked before Hydra creates the run folder
(:mod:`lcdicd_zoo.commands.preflight`); a run that fails later without having written anything of its
own leaves no run folder either (Hydra's ``.hydra/`` and log file are removed with it).
"""

from __future__ import annotations

import importlib
import os
import re
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NoReturn

from lcdicd_zoo.configs import config_dir
from lcdicd_zoo.errors import UserError

__all__ = ["config_dir", "main", "run_command", "usage"]

COMMAND_ENV = "LCDICD_ZOO_COMMAND"
STARTED = time.time() - 1.0  # folders modified since (a second of slack for coarse mtimes) are this run's


@dataclass(frozen=True)
class Command:
    name: str
    target: str  # "module:function" taking the composed DictConfig
    config_name: str  # primary config under conf/
    help: str


COMMANDS: dict[str, Command] = {
    c.name: c
    for c in (
        Command(
            "benchmark",
            "lcdicd_zoo.commands.benchmark:run",
            "benchmark",
            "generate (or reuse) and validate a benchmark; print its summary and write a preview sheet",
        ),
        Command(
            "train",
            "lcdicd_zoo.commands.train:run",
            "train",
            "train a model (model=<name> of conf/model/) on a benchmark and export it to the model cache",
        ),
        Command(
            "eval",
            "lcdicd_zoo.commands.eval:run",
            "eval",
            "run change detectors head to head (top-X,Y protocol); write tables, figures, metrics.json",
        ),
        Command(
            "convert",
            "lcdicd_zoo.commands.convert:run",
            "convert",
            "convert <format> SRC DST: a dataset's native layout (pairs, vl_cmu_cd, pcd, changesim, nclt) "
            "-> format v1",
        ),
        Command(
            "predict",
            "lcdicd_zoo.commands.predict:run",
            "predict",
            "run one detector on your images: predict method=<m> query=<image|folder> map=<folder|benchmark>",
        ),
        Command(
            "speed",
            "lcdicd_zoo.commands.speed:run",
            "speed",
            "time LCD and ICD per query for map sizes M = 100 / 1,000 / 10,000 (synthetic features)",
        ),
        Command(
            "list",
            "lcdicd_zoo.commands.list_options:run",
            "list",
            "list the options of every config group (methods, models, proposals, ...) with a description",
        ),
        Command(
            "export",
            "lcdicd_zoo.commands.export:run",
            "export",
            "export a model (model=<name>, of conf/model/) or a feature as ONNX, checked against torch",
        ),
        Command(
            "zoo",
            "lcdicd_zoo.commands.zoo:run",
            "zoo",
            "rerun the baselines/ cards' configs; rewrite their metafiles and README results",
        ),
        Command(
            "leaderboard",
            "lcdicd_zoo.commands.leaderboard:run",
            "leaderboard",
            "every card's method on one benchmark, one run per setting: one table, a figure, the index",
        ),
    )
}


def usage() -> str:
    width = max(len(n) for n in COMMANDS)
    lines = [
        "usage: python -m lcdicd_zoo <command> [hydra overrides ...]",
        "",
        "commands:",
        *(f"  {c.name:<{width}}  {c.help}" for c in COMMANDS.values()),
        "",
        "Everything after the command goes to Hydra: key=value overrides, group=option choices,",
        "--cfg job (print the config), --help (the command's config groups), -m (multirun).",
        f"Configs: {config_dir()}",
    ]
    return "\n".join(lines)


def _load(target: str) -> Callable:
    module, func = target.split(":")
    return getattr(importlib.import_module(module), func)


def _fail(exc: BaseException) -> NoReturn:
    message = " ".join(str(exc).split("\n")).strip()
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def construction_error(exc: BaseException) -> UserError:
    """Hydra's "Error in call to target" as one line naming the node's key (its ``full_key``) and what
    the constructor said; a constructor's own :class:`UserError` as it is."""
    cause = exc.__cause__
    if isinstance(cause, UserError):
        return cause
    found = re.search(r"^full_key: (\S+)", str(exc), re.M)
    target = re.search(r"target '([^']+)'", str(exc))
    key = found.group(1) if found else (target.group(1) if target else "config")
    said = " ".join(str(cause if cause is not None else exc).split())
    return UserError(f"{key}: cannot be built: {type(cause).__name__ if cause else 'error'}: {said}")


def _discard_empty_run() -> None:
    """Remove the run folder Hydra made if the run wrote nothing but Hydra's own files into it."""
    import logging

    from hydra.core.hydra_config import HydraConfig

    if not HydraConfig.initialized():
        return
    hc = HydraConfig.get()
    out = Path(hc.runtime.output_dir).resolve()
    for handler in list(logging.root.handlers):
        if isinstance(handler, logging.FileHandler) and Path(handler.baseFilename).resolve().parent == out:
            handler.close()
            logging.root.removeHandler(handler)
    own = [out / ".hydra" if hc.output_subdir else None, out / f"{hc.job.name}.log"]
    others = [p for p in out.rglob("*") if p.is_file() and not any(o and o in (p, *p.parents) for o in own)]
    if others:
        return
    touched = {f: f.stat().st_mtime >= STARTED for f in (out, *out.parents)}  # before removing changes them
    for path in own:
        if path is not None and path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        elif path is not None:
            path.unlink(missing_ok=True)
    cwd = Path.cwd().resolve()
    for folder in sorted((p for p in out.rglob("*") if p.is_dir()), key=lambda p: -len(p.parts)):
        folder.rmdir()
    for folder in (out, *out.parents):
        if folder == cwd or folder in cwd.parents or not touched[folder] or any(folder.iterdir()):
            break
        folder.rmdir()


def _wrap(task: Callable) -> Callable:
    """Turn a UserError from the task into one clear message and exit status 2, leaving no empty run."""

    from hydra.errors import InstantiationException

    def run(cfg):  # noqa: ANN001 - Hydra passes a DictConfig
        try:
            return task(cfg)
        except UserError as exc:
            _discard_empty_run()
            _fail(exc)
        except InstantiationException as exc:  # a component built during the run refused its config
            _discard_empty_run()
            _fail(construction_error(exc))

    run.__name__ = task.__name__
    run.__module__ = task.__module__
    return run


def quote(value: str) -> str:
    """``value`` as a single-quoted Hydra override value (any path: spaces, commas, ``=``, quotes)."""
    body = re.sub(r"(\\*)'", lambda m: m.group(1) * 2 + "\\'", value)
    body = re.sub(r"(\\+)$", lambda m: m.group(1) * 2, body)
    return f"'{body}'"


_OVERRIDE = re.compile(r"^[+~]{0,2}(convert|converter|hydra|seed|cache_dir|output_dir)([.@/][\w.@/]*)?=")


def _looks_like_override(arg: str) -> bool:
    """``convert.min_area_px=2`` where SRC or DST should be: a forgotten positional argument."""
    return bool(_OVERRIDE.match(arg))


def convert_overrides(rest: Sequence[str]) -> list[str]:
    """``convert <format> SRC DST [overrides]`` -> Hydra overrides (``converter=<format>``, ``convert.src``,
    ``convert.dst``); refused when the three positional arguments are not there."""
    args = list(rest)
    if any(a.startswith("-") for a in args[:3]):
        return args  # --help, --cfg job, ...: Hydra answers them
    if len(args) < 3 or "=" in args[0] or any(_looks_like_override(a) for a in args[1:3]):
        print(
            "error: usage: python -m lcdicd_zoo convert <format> SRC DST [overrides]\n"
            "formats: pairs, vl_cmu_cd, pcd, changesim, nclt (python -m lcdicd_zoo list converter)",
            file=sys.stderr,
        )
        sys.exit(2)
    positional = args[:3]  # SRC and DST are paths: they may hold any character, "=" included
    fmt, src, dst = positional
    return [f"converter={fmt}", f"convert.src={quote(src)}", f"convert.dst={quote(dst)}", *args[3:]]


def predict_overrides(rest: Sequence[str]) -> list[str]:
    """``predict +experiment=zoo_<card> ...``: the card's method (its experiment's ``methods[0]``) as
    ``method=<name>``, unless the command line names one (predict runs one method; eval a list).
    The card's own settings of its method (eval's layout, ``method.<name>.<key>``) become
    ``method.<key>`` of predict's one method node when that method runs, and are dropped otherwise."""
    import yaml

    rest = list(rest)
    experiments = [a.split("=", 1)[1] for a in rest if a.lstrip("+").startswith("experiment=")]
    if not experiments:
        return rest
    path = config_dir() / "experiment" / f"{experiments[-1]}.yaml"
    if not path.is_file():
        return rest  # Hydra names the missing option
    card = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    methods = card.get("methods") or []
    if not methods:
        return rest
    named = [a.split("=", 1)[1] for a in rest if a.lstrip("+~").split("=")[0] == "method" and "=" in a]
    runs = named[-1] if named else methods[0]
    own = (card.get("method") or {}).get(methods[0]) or {}
    extra = [] if named else [f"method={runs}"]
    if own:
        extra.append(f"~method.{methods[0]}")
    if runs == methods[0]:
        extra += [f"method.{k}={_override_value(v)}" for k, v in own.items()]
    at = max(i for i, a in enumerate(rest) if a.lstrip("+").startswith("experiment=")) + 1
    return [*rest[:at], *extra, *rest[at:]]  # beside the experiment: before any flag (``--cfg job``)


def _override_value(value: object) -> str:
    """A YAML value as a Hydra override's right-hand side (flow style: ``true``, ``[1, 2]``, ``'a b'``)."""
    import yaml

    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


def run_command(name: str, overrides: Sequence[str]) -> None:
    command = COMMANDS[name]
    before = os.environ.get(COMMAND_ENV)
    os.environ[COMMAND_ENV] = name  # for DDP workers Lightning starts during the run
    try:
        _run(name, command, overrides)
    finally:  # an in-process caller (the Python API, tests) gets its environment back
        if before is None:
            os.environ.pop(COMMAND_ENV, None)
        else:
            os.environ[COMMAND_ENV] = before


def _run(name: str, command: Command, overrides: Sequence[str]) -> None:
    import hydra

    from lcdicd_zoo.commands.preflight import preflight

    try:
        preflight(name, command.config_name, config_dir(), overrides)
    except UserError as exc:
        _fail(exc)
    sys.argv = [sys.argv[0], *overrides]
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    app = hydra.main(version_base="1.3", config_path=str(config_dir()), config_name=command.config_name)
    try:
        app(_wrap(_load(command.target)))()
    except (HydraException, OmegaConfBaseException) as exc:
        # Hydra reports errors of the run itself; these come from paths it leaves bare (e.g. --help).
        from lcdicd_zoo.commands.preflight import one_line

        print(f"error: {type(exc).__name__}: {one_line(exc)}", file=sys.stderr)
        sys.exit(2)


def main(argv: Sequence[str] | None = None) -> None:
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in COMMANDS:
        name, rest = args[0], args[1:]
        if name == "list" and rest and "=" not in rest[0] and not rest[0].startswith("-"):
            rest = [f"list.group={rest[0]}", *rest[1:]]  # `list feature` reads as `list list.group=feature`
        elif name == "convert":
            rest = convert_overrides(rest)
        elif name == "predict":
            rest = predict_overrides(rest)
    elif os.environ.get(COMMAND_ENV) in COMMANDS and (
        not args or not args[0].startswith("-") and "=" in args[0]
    ):
        # A DDP worker re-launched by Lightning: the command comes from the environment.
        name, rest = os.environ[COMMAND_ENV], args
    elif not args or args[0] in ("-h", "--help", "help"):
        print(usage())
        sys.exit(0 if args else 2)
    else:
        print(f"error: unknown command {args[0]!r}\n\n{usage()}", file=sys.stderr)
        sys.exit(2)
    run_command(name, rest)
