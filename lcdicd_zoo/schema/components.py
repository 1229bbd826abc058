"""A component node is checked by its ``_target_``'s constructor: the constructor is the schema.

:func:`check_component` resolves the node's ``_target_`` and reads what its constructor takes
(``inspect.signature`` and ``typing.get_type_hints(..., include_extras=True)``): a key it does not take,
a required key left out, a wrong type, range or choice is refused in one line naming the full key;
then the component's own ``check_settings(settings, key)`` (a rule between settings) runs on the
node's settings with the constructor's defaults filled in. A nested node with its own ``_target_`` is
checked by its own target, whatever the parent's annotation says. A user's own ``_target_`` is checked
the same way, as far as its constructor is annotated (an unannotated parameter takes anything); one
that does not import here passes, left to the run (which reports it in one line too).
"""

from __future__ import annotations

import functools
import inspect
import json
import sys
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Annotated, Any

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.schema.construct import (
    HYDRA_KEYS,
    _locate,
    check_object,
    check_optimizer,
    check_scheduler,
    target_of,
)
from lcdicd_zoo.schema.paths import EXPORTED_MODEL
from lcdicd_zoo.schema.types import HOOKS, MISSING, _fail, check


def _exported_model(value: Any, key: str) -> None:
    if value is not None:
        check(Annotated[str, EXPORTED_MODEL], value, key)


#: nodes (as canonical JSON) that passed in this preflight: the run's interpolations (``${generic_ae}``
#: in a feature, a method and a baseline) repeat the same node, checked once
PASSED: set[str] = set()
#: the top-level key of each top-level component node (canonical JSON -> key): a node interpolated
#: elsewhere (``feature.model`` is ``${generic_ae}``) is refused under the key the user sets it by
OWNERS: dict[str, str] = {}


def _canonical(node: Any) -> str:
    return json.dumps(node, sort_keys=True, default=str)


def start(config: Mapping[str, Any]) -> None:
    """A new preflight of ``config``: forget what passed (the file system may have changed since) and
    note the top-level component nodes."""
    PASSED.clear()
    OWNERS.clear()
    for key, node in config.items():
        if isinstance(node, Mapping) and "_target_" in node:
            OWNERS.setdefault(_canonical(node), str(key))


def _once(fn: Callable[[Any, str], None]) -> Callable[[Any, str], None]:
    """``fn`` run once per distinct node content in a preflight (its result depends on that alone)."""

    def run(node: Any, key: str) -> None:
        seen = f"{fn.__name__}:{_canonical(node)}"
        if seen not in PASSED:
            fn(node, key)
            PASSED.add(seen)

    return run


#: the checks a component names with ``lcdicd_zoo.markers.Check`` (they need torch, Hydra or the cache)
CHECKS: dict[str, Callable[[Any, str], None]] = {
    "optimizer": _once(check_optimizer),
    "scheduler": _once(check_scheduler),
    "built": _once(check_object),
    "exported_model": _exported_model,
}
HOOKS.update(CHECKS)


@dataclass(frozen=True)
class Settings:
    """What a constructor takes: each keyword parameter's type and default (``MISSING``: required)."""

    name: str  # the callable's name, for the unknown-key message
    params: dict[str, tuple[Any, Any]]
    open: bool  # it takes ``**kwargs``: any other key passes to it
    rule: Callable[[dict[str, Any], str], None] | None  # ``check_settings(settings, key)``


def _hint(fn: Any, param: inspect.Parameter) -> Any:
    """One parameter's type, with its ``Annotated`` markers; ``Any`` where it is not annotated or its
    annotation names what is not importable at run time (a ``TYPE_CHECKING`` import)."""
    ann = param.annotation
    if ann is inspect.Parameter.empty:
        return Any
    if not isinstance(ann, str):
        return ann
    module = sys.modules.get(getattr(fn, "__module__", ""), None)
    try:  # what typing.get_type_hints does for one annotation, markers kept
        return eval(ann, dict(vars(module)) if module is not None else {})  # noqa: S307 - the class's own annotation
    except Exception:  # noqa: BLE001 - NameError, TypeError: an annotation this check cannot read
        return Any


@functools.cache
def settings_of(fn: Any) -> Settings | None:
    """What ``fn`` (a class or a function) takes; None when it has no signature (a builtin)."""
    init = fn.__init__ if isinstance(fn, type) else fn
    try:
        signature = inspect.signature(fn)
    except (TypeError, ValueError):
        return None
    try:
        hints = typing.get_type_hints(init, include_extras=True)
    except Exception:  # noqa: BLE001 - one annotation it cannot resolve: read them one by one
        hints = {}
    params: dict[str, tuple[Any, Any]] = {}
    for p in signature.parameters.values():
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY):
            default = MISSING if p.default is p.empty else p.default
            params[p.name] = (hints[p.name] if p.name in hints else _hint(fn, p), default)
    is_open = any(p.kind is p.VAR_KEYWORD for p in signature.parameters.values())
    rule = getattr(fn, "check_settings", None) if isinstance(fn, type) else None
    return Settings(getattr(fn, "__name__", str(fn)), params, is_open, rule)


def model_keys(config: Mapping[str, Any]) -> list[str]:
    """The trainable models composed into a command's config (``model@<name>: <name>`` in its YAML),
    in config order: a top-level node whose ``name`` is its key and whose ``_target_`` trains (``fit``
    and ``key``, :class:`~lcdicd_zoo.context.Trainable`). They need no field in the command's schema:
    each is checked by its own target."""
    keys = []
    for key, node in config.items():
        if not isinstance(node, Mapping) or node.get("name") != key or "_target_" not in node:
            continue
        try:
            cls = _locate(str(node["_target_"]))
        except Exception:  # noqa: BLE001 - not importable: not a model this check can recognise
            continue
        if callable(getattr(cls, "fit", None)) and callable(getattr(cls, "key", None)):
            keys.append(str(key))
    return keys


def check_component(node: Any, key: str) -> None:
    """Check a ``_target_`` node against its target's constructor (see the module's docstring)."""
    if not isinstance(node, dict) or "_target_" not in node:
        raise ConfigError(f"{key}: expected a component config with a _target_, got {node!r}")
    _once(_check_component)(node, OWNERS.get(_canonical(node), key))


def _check_component(node: dict[str, Any], key: str) -> None:
    target = str(node["_target_"])
    try:
        fn = target_of(node, key)
    except ConfigError:
        if target.startswith("lcdicd_zoo."):
            raise  # a shipped component that does not import: a renamed class, a typo
        return  # a user's own package, not importable here: left to the run
    settings = settings_of(fn)
    if settings is None:
        return
    partial = bool(node.get("_partial_"))  # called later with the rest of its arguments
    filled: dict[str, Any] = {}
    for name, (tp, default) in settings.params.items():
        value = node.get(name, MISSING)
        if value is MISSING:
            if default is MISSING and not partial:
                raise _fail(f"{key}.{name}", tp, MISSING)
            filled[name] = default
            continue
        check(tp, value, f"{key}.{name}")
        filled[name] = value
    if not settings.open:
        for name in node:
            if str(name) not in HYDRA_KEYS and str(name) not in settings.params:
                takes = ", ".join(settings.params) or "no arguments"
                raise ConfigError(f"{key}.{name}: unknown key; {settings.name} takes {takes}")
    if settings.rule is not None and not partial:
        settings.rule(filled, key)


HOOKS["component"] = check_component
