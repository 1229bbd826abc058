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
    "group",
    [
        "proposal",
        "fusion",
        "pooling",
        "feature",
        "method",
        "data",
        "ae_variant",
        "model",
        "trainer",
        "retrieval",
        "registration",
    ],
)
def test_every_group_option_composes(group: str) -> None:
    config = "train" if group == "model" else "eval"
    for option in sorted(p.stem for p in (CONF / group).glob("*.yaml")):
        override = f"+{group}={option}" if group == "ae_variant" else f"{group}={option}"
        if group == "method":
            override = f"+method@method.extra={option}"
        cfg = compose(config, [override, *(["data.root=/x"] if option == "folder" else [])])
        if group == "proposal":  # the proposal interface: boxes(image, annotations) (architecture §6.1)
            assert callable(instantiate(cfg[group]).boxes)
        elif group in ("fusion", "pooling", "registration"):
            assert callable(instantiate(cfg[group]))


def test_commands_have_their_configs() -> None:
    from lcdicd_zoo.cli import COMMANDS

    for command in COMMANDS.values():
        assert (Path(CONF) / f"{command.config_name}.yaml").is_file()
        compose(command.config_name)


def test_model_configs_are_named_after_their_files() -> None:
    """A model's ``name`` (its cache folder and ``train model=<name>``) is its config file's name."""
    for path in sorted((CONF / "model").glob("*.yaml")):
        cfg = compose("train", [f"model={path.stem}"])
        assert cfg[path.stem].name == path.stem


def test_list_prints_every_option_with_its_description(tmp_path: Path) -> None:
    """``list`` reads the groups from the config search path: every shipped file, and a user's own
    option added with hydra.searchpath, each with the first sentence of its header comment."""
    import subprocess
    import sys

    from lcdicd_zoo.commands.list_options import GROUPS, description

    assert (
        description("# @package x\n# First sentence. Second.\n#   python -m x\nk: 1\n") == "First sentence."
    )
    assert description("k: 1  # not a header\n") == ""
    assert (
        description("# Noise: i.i.d. uniform (Wang et al. 2004). More.\n")
        == "Noise: i.i.d. uniform (Wang et al. 2004)."
    )
    mine = tmp_path / "myconf" / "feature"
    mine.mkdir(parents=True)
    (mine / "colorhist.yaml").write_text("# Colour histograms of each crop.\n_target_: x.Y\n")
    r = subprocess.run(
        [sys.executable, "-m", "lcdicd_zoo", "list", f"hydra.searchpath=[file://{tmp_path / 'myconf'}]"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    listed: dict[str, dict[str, str]] = {}
    for line in r.stdout.splitlines():
        if line.endswith("/") and not line.startswith(" "):
            group = listed.setdefault(line[:-1], {})
        elif line.startswith("  "):
            option, _, text = line.strip().partition(" ")
            group[option] = text.strip()
    assert list(listed) == list(GROUPS)
    for name in GROUPS:
        shipped = {p.stem: description(p.read_text()) for p in (CONF / name).glob("*.yaml")}
        assert all(shipped.values()), f"{name}: an option without a header comment"
        assert {k: v for k, v in listed[name].items() if k in shipped} == shipped
    assert listed["feature"]["colorhist"] == "Colour histograms of each crop."
    assert not list(tmp_path.glob("*.log")) and not (tmp_path / "outputs").exists()  # listing writes nothing
    bad = subprocess.run([sys.executable, "-m", "lcdicd_zoo", "list", "nosuch"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert bad.returncode == 2 and "no config group 'nosuch'" in bad.stderr
