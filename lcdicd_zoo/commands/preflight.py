"""Check a command's config before Hydra starts the run, so a refused one writes nothing.

``python -m lcdicd_zoo <command> [overrides]`` composes the config here first, with the same config
search path and overrides Hydra will use (``hydra.searchpath`` included), and runs the command's
schema (:func:`lcdicd_zoo.schema.validate`) on it; for a multirun, on every job of the sweep. A
composition error (an unknown key, a missing group option) or a refused value raises
:class:`~lcdicd_zoo.errors.ConfigError` with one line. Informational flags (``--help``, ``--cfg``,
``--info``, ...) and a different primary config (``--config-name`` / ``--config-dir``) skip it: the
command then checks its config when it starts.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from lcdicd_zoo.errors import ConfigError

#: commands that act on one ``model=<name>`` option, whose config sits under ``<name>.*``
MODEL_COMMANDS = ("train", "export")
MAX_JOBS = 256  # sweeps larger than this are checked job by job as they run


def one_line(exc: BaseException) -> str:
    """Hydra's and OmegaConf's multi-line messages as one line (their detail lines dropped)."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    if "Config search path:" in lines:  # Hydra's list of config sources: not the user's mistake
        lines = lines[: lines.index("Config search path:")]
    keep = [ln for ln in lines if not ln.startswith(("full_key:", "object_type=", "reference_type="))]
    return " ".join(keep) or type(exc).__name__


def _jobs(cfg, overrides: Sequence[str]) -> list[list[str]] | None:
    """The override lists of a sweep's jobs (the basic sweeper's expansion), or None if not expandable."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    if cfg.hydra.runtime.choices.get("hydra/sweeper") != "basic":
        return None
    params = cfg.hydra.sweeper.get("params") or {}
    arguments = [f"{k}={v}" for k, v in params.items()] + list(overrides)
    parsed = OverridesParser.create().parse_overrides(arguments)
    jobs = [job for batch in BasicSweeper.split_arguments(parsed, None) for job in batch]
    return jobs if len(jobs) <= MAX_JOBS else None


def preflight(command: str, config_name: str, config_dir: Path, args: Sequence[str]) -> None:
    """Compose ``command``'s config from the command line ``args`` and validate it (every job of a sweep)."""
    from hydra import initialize_config_dir
    from hydra._internal.utils import get_args_parser
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from hydra.types import RunMode
    from omegaconf.errors import OmegaConfBaseException

    from lcdicd_zoo.schema import validate

    parsed = get_args_parser().parse_args(list(args))
    informational = parsed.help or parsed.hydra_help or parsed.cfg or parsed.info or parsed.shell_completion
    other_config = parsed.config_path or parsed.config_name or parsed.config_dir or parsed.experimental_rerun
    if informational or other_config:
        return
    overrides = list(parsed.overrides)
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(config_dir), version_base="1.3", job_name=command):
            hydra = GlobalHydra.instance().hydra
            mode = RunMode.MULTIRUN if parsed.multirun else RunMode.RUN
            cfg = hydra.compose_config(config_name, overrides, run_mode=mode, with_log_configuration=False)
            multirun = parsed.multirun or str(cfg.hydra.mode) == "RunMode.MULTIRUN"
            jobs = _jobs(cfg, overrides) if multirun else None
            configs = (
                [hydra.compose_config(config_name, job, run_mode=RunMode.RUN) for job in jobs]
                if jobs
                else [cfg]
            )
            for job_cfg in configs:
                model = job_cfg.hydra.runtime.choices.get("model") if command in MODEL_COMMANDS else None
                validate(command, job_cfg, model=model)
    except (HydraException, OmegaConfBaseException) as exc:
        raise ConfigError(one_line(exc)) from None
    finally:
        GlobalHydra.instance().clear()
