"""Command-line entry: ``python -m lcdicd_zoo <command> [hydra overrides]``.

``@hydra.main`` owns ``sys.argv``, so the subcommand is taken off first and everything after it is
handed to Hydra unchanged (``--cfg job``, ``--help``, ``-m`` work). The command is also put in the
environment (``LCDICD_ZOO_COMMAND``) because Lightning's DDP launcher re-runs ``python -m
lcdicd_zoo.__main__ <overrides>`` for each worker, without the subcommand.
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from lcdicd_zoo.configs import config_dir
from lcdicd_zoo.errors import UserError

__all__ = ["config_dir", "main", "run_command", "usage"]

COMMAND_ENV = "LCDICD_ZOO_COMMAND"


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
            "train a model (model=generic_ae | ae_baseline) on a benchmark and export it to the model cache",
        ),
        Command(
            "eval",
            "lcdicd_zoo.commands.eval:run",
            "eval",
            "run change detectors head to head (top-X,Y protocol); write tables, figures, metrics.json",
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
            "zoo",
            "lcdicd_zoo.commands.zoo:run",
            "zoo",
            "rerun the baselines/ cards' configs; rewrite their metafiles, results and the index",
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


def _wrap(task: Callable) -> Callable:
    """Turn a UserError from the task into one clear message and exit status 2."""

    def run(cfg):  # noqa: ANN001 - Hydra passes a DictConfig
        try:
            return task(cfg)
        except UserError as exc:
            print(f"error: {exc}", file=sys.stderr)
            sys.exit(2)

    run.__name__ = task.__name__
    run.__module__ = task.__module__
    return run


def run_command(name: str, overrides: Sequence[str]) -> None:
    import hydra

    command = COMMANDS[name]
    os.environ[COMMAND_ENV] = name
    sys.argv = [sys.argv[0], *overrides]
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    app = hydra.main(version_base="1.3", config_path=str(config_dir()), config_name=command.config_name)
    try:
        app(_wrap(_load(command.target)))()
    except (HydraException, OmegaConfBaseException) as exc:
        # Hydra reports errors of the run itself; these come from paths it leaves bare (e.g. --help).
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr)
        sys.exit(2)


def main(argv: Sequence[str] | None = None) -> None:
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in COMMANDS:
        name, rest = args[0], args[1:]
        if name == "list" and rest and "=" not in rest[0] and not rest[0].startswith("-"):
            rest = [f"list.group={rest[0]}", *rest[1:]]  # `list feature` reads as `list list.group=feature`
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
