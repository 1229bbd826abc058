"""``python -m lcdicd_zoo list [group]``: every option of the config groups, with its one-line description.

The options are the YAML files Hydra finds in each group, on every config search path (the package's
``conf/`` and any ``hydra.searchpath`` entry), so a user's own component is listed like a built-in
one. The description is the first comment line of the file, after a ``# @package`` line.
"""

from __future__ import annotations

import importlib.resources
import re
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.schema import validate

#: the component groups; ``list`` without a group prints these
GROUPS = (
    "method",
    "model",
    "proposal",
    "feature",
    "fusion",
    "pooling",
    "retrieval",
    "registration",
    "data",
    "trainer",
    "experiment",
    "ae_variant",
    "converter",
)


def description(text: str) -> str:
    """The first sentence of a YAML file's leading comment ("" if none).

    The comment's lines are joined up to the first blank comment line or indented example line
    (``#   python -m ...``); a ``# @package`` directive is skipped.
    """
    parts: list[str] = []
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped.startswith("#"):
            if parts or stripped:
                break
            continue
        body = stripped[1:]
        if body.strip().startswith("@package"):
            continue
        if not body.strip() or body.startswith("  "):
            if parts:
                break
            continue
        parts.append(body.strip())
    joined = " ".join(parts)
    end = re.search(r"\.\s+(?=[A-Z])", joined)  # a sentence ends before a capital: "i.i.d. noise" does not
    return joined if end is None else joined[: end.start() + 1]


def _group_files(schema: str, path: str, group: str) -> list:
    """The ``*.yaml`` files of ``group`` in one config source of the run (file:// or pkg://)."""
    if schema == "file":
        folder = Path(path) / group
    elif schema == "pkg":
        folder = importlib.resources.files(path.replace("/", ".")).joinpath(group)
    else:  # structured configs have no files
        return []
    return (
        sorted((f for f in folder.iterdir() if f.name.endswith(".yaml")), key=lambda f: f.name)
        if folder.is_dir()
        else []
    )


def group_options(group: str) -> dict[str, str]:
    """``{option: description}`` of one config group over the run's search path (first source wins)."""
    options: dict[str, str] = {}
    for source in HydraConfig.get().runtime.config_sources:
        if source.provider == "hydra":  # Hydra's own configs (hydra/launcher, ...)
            continue
        for f in _group_files(source.schema, source.path, group):
            options.setdefault(f.name[: -len(".yaml")], description(f.read_text(encoding="utf-8")))
    return dict(sorted(options.items()))


def run(cfg: DictConfig) -> dict[str, dict[str, str]]:
    validate("list", cfg)
    wanted = cfg.list.group
    groups = GROUPS if wanted is None else (str(wanted),)
    listing = {g: group_options(g) for g in groups}
    if wanted is not None and not listing[str(wanted)]:
        raise ConfigError(f"no config group {wanted!r}; groups: {', '.join(GROUPS)}")
    for group, options in listing.items():
        print(f"{group}/")
        width = max((len(o) for o in options), default=0)
        for option, text in options.items():
            print(f"  {option:<{width}}  {text}")
    return listing
