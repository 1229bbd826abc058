"""Every config group option and experiment composes; experiment files state their command."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import compose
from hydra.utils import instantiate

from lcdicd_zoo.cli import config_dir

CONF = config_dir()
EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_composes_and_states_its_command(name: str) -> None:
    text = (CONF / "experiment" / f"{name}.yaml").read_text()
    assert text.startswith("# @package _global_") and "python -m lcdicd_zoo" in text
    cfg = compose("eval", [f"+experiment={name}"])
    for method in cfg.methods:
        assert method in cfg.method, f"{name}: methods names {method!r}, which has no method.{method} config"


@pytest.mark.parametrize(
    "group", ["proposal", "fusion", "pooling", "feature", "method", "data", "ae_variant", "model", "trainer"]
)
def test_every_group_option_composes(group: str) -> None:
    config = "train" if group == "model" else "eval"
    for option in sorted(p.stem for p in (CONF / group).glob("*.yaml")):
        override = f"+{group}={option}" if group == "ae_variant" else f"{group}={option}"
        if group == "method":
            override = f"+method@method.extra={option}"
        cfg = compose(config, [override, *(["data.root=/x"] if option == "folder" else [])])
        if group in ("proposal", "fusion", "pooling"):
            assert callable(instantiate(cfg[group]))


def test_commands_have_their_configs() -> None:
    from lcdicd_zoo.cli import COMMANDS

    for command in COMMANDS.values():
        assert (Path(CONF) / f"{command.config_name}.yaml").is_file()
        compose(command.config_name)
