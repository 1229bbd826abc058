"""``python -m lcdicd_zoo list [group]``: every option of the config groups, with its one-line description.

The options are the YAML files Hydra finds in each group, on every config search path (the package's
``conf/`` and any ``hydra.searchpath`` entry), so a user's own component is listed like a built-in
one. The description is the first comment line of the file, after a ``# @package`` line.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path

from hydra.core.global_hydra import GlobalHydra
from hydra.core.object_type import ObjectType
from omegaconf import DictConfig

from lcdicd_zoo.errors import ConfigError

#: the component groups; ``list`` without a group prints these
GROUPS = (
    "method",
    "model",
    "proposal",
    "feature",
    "fusion",
    "pooling",
    "data",
    "trainer",
    "experiment",
    "ae_variant",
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
    end = joined.find(". ")
    return joined if end < 0 else joined[: end + 1]


def _read(source, group: str, option: str) -> str:
    """The text of ``group/option.yaml`` in one Hydra config source (file:// or pkg://)."""
    rel = f"{group}/{option}.yaml"
    if source.scheme() == "file":
        return (Path(source.path) / rel).read_text(encoding="utf-8")
    if source.scheme() == "pkg":
        return (
            importlib.resources.files(source.path.replace("/", ".")).joinpath(rel).read_text(encoding="utf-8")
        )
    return ""


def group_options(group: str) -> dict[str, str]:
    """``{option: description}`` of one config group over the whole search path (first source wins)."""
    loader = GlobalHydra.instance().config_loader()
    options: dict[str, str] = {}
    for source in loader.get_sources():
        if source.provider == "hydra" or not source.is_group(group):
            continue
        for option in source.list(group, results_filter=ObjectType.CONFIG):
            options.setdefault(option, description(_read(source, group, option)))
    return dict(sorted(options.items()))


def run(cfg: DictConfig) -> dict[str, dict[str, str]]:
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
