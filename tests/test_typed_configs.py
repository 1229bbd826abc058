"""Typed configs (lcdicd_zoo.schema): every shipped config passes, wrong values fail with one line that
says what was expected, and a user's own component configs pass through to their constructors."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import pytest
from helpers import compose
from omegaconf import OmegaConf, open_dict

from lcdicd_zoo.cli import COMMANDS, config_dir
from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.schema import validate
from lcdicd_zoo.schema.types import Len, Max, Min, describe

CONF = config_dir()
REQUIRED = {
    "export": ["out=/tmp/x"],
    "benchmark": [],
    "convert": [f"convert.src={CONF}", "convert.dst=/tmp/x"],  # any folder: only its existence counts
    "predict": [f"query={CONF}", f"map={CONF}"],
    "leaderboard": [f"leaderboard.root={CONF.parent / 'baselines'}"],
}


def test_the_words_for_each_type() -> None:
    """describe() is what every message says after 'expected'."""
    PositiveInt = Annotated[int, Min(1)]
    assert describe(PositiveInt | Literal["all"]) == "a positive int or 'all'"
    assert describe(Annotated[int, Min(0)]) == "a non-negative int"
    assert describe(Annotated[float, Min(0, open=True), Max(1)]) == "a number in (0, 1]"
    assert describe(Annotated[int, Min(0), Max(2**32 - 1)]) == "an int in [0, 4294967295]"
    assert describe(Annotated[list[PositiveInt], Len(1)]) == "a non-empty list of positive ints"
    assert describe(Annotated[list[PositiveInt], Len(2, 2)]) == "a list of 2 positive ints"
    assert describe(Literal["coverage", "iou"]) == "one of 'coverage', 'iou'"
    assert describe(str | None) == "a string or null"


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_shipped_command_config_passes(command: str) -> None:
    cfg = compose(COMMANDS[command].config_name, REQUIRED.get(command, []), return_hydra_config=True)
    model = cfg.hydra.runtime.choices.get("model") if command in ("train", "export") else None
    validate(command, cfg, model=model)


def test_a_users_own_component_passes_unchecked() -> None:
    """The README recipe's config (a _target_ of a user's package that does not import here) is left to
    the run; the shipped ones next to it are checked by their constructors. (Every group's options:
    tests/test_constructor_schema.py.)"""
    cfg = compose("eval")
    with open_dict(cfg):
        cfg.feature = OmegaConf.create(
            {"_target_": "mypkg.colorhist.ColorHistogram", "bins": 6, "size": [24, 24]}
        )
    validate("eval", cfg)
    with open_dict(cfg):
        cfg.proposal = OmegaConf.create({"_target_": "lcdicd_zoo.proposals.grid.Grid5Proposals", "n": 3})
    with pytest.raises(ConfigError, match=r"^proposal.n: unknown key; Grid5Proposals takes no arguments$"):
        validate("eval", cfg)


def test_the_python_api_validates_too(tmp_path: Path) -> None:
    """``commands.eval.run`` (not only the CLI) refuses a bad value before any work."""
    from lcdicd_zoo.commands.eval import run

    cfg = compose("eval", ["eval.cell_px=0", f"output_dir={tmp_path / 'out'}", f"data.cache_dir={tmp_path}"])
    with pytest.raises(ConfigError, match=r"^eval.cell_px: expected a positive int, got 0$"):
        run(cfg)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("override", "match"),
    [
        ("method.lcdicd.opr_weighting=total", r"^method.lcdicd.opr_weighting: expected"),
        ("proposal.strides=[0.25,0.5,0.5]", r"^proposal.strides: need one stride per size"),
        ("proposal.sizes=[1.5,0.5]", r"^proposal.sizes"),
    ],
)
def test_proposal_and_nbnn_weighting_keys_are_checked(override: str, match: str) -> None:
    """The new keys are in the closed schema: a wrong value is one line naming the key."""
    validate("eval", compose("eval", ["proposal=dense"]))
    with pytest.raises(ConfigError, match=match):
        validate("eval", compose("eval", ["proposal=dense", override]))
