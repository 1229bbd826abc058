"""Third-party components built up front: a constructor's refusal as one line naming the key.

A shipped component's settings are read from its constructor (``schema/components.py``). What a
constructor of another package takes is checked here, where a component's annotation asks for it
with a ``lcdicd_zoo.markers.Check`` marker (an optimiser, a scheduler, a metric-learning loss or miner):

- :func:`check_keys`: its ``_target_`` imports and every key is a parameter of the callable (unless it
  takes ``**kwargs``): ``generic_ae.module.optimizer.foo: unknown key; Adam takes params, lr, ...``;
- :func:`check_built`: it is built (optimisers and schedulers on a one-parameter dummy), and what its
  constructor raises becomes one :class:`ConfigError`; a constructor's own :class:`UserError` keeps its
  message (it names its key already).

Run time keeps a fallback for what is built later (``cli``: Hydra's ``InstantiationException`` as
one line naming the node's ``full_key``).
"""

from __future__ import annotations

import importlib
import inspect
import re
from collections.abc import Callable
from typing import Any

from lcdicd_zoo.errors import ConfigError, UserError

#: Hydra's own keys of a ``_target_`` node (not constructor arguments)
HYDRA_KEYS = {"_target_", "_recursive_", "_partial_", "_convert_", "_args_"}
#: words a constructor's message uses for a key (torch.optim says "learning rate" for ``lr``)
ALIASES = {"learning rate": "lr"}


def one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def target_of(node: Any, key: str) -> Callable[..., Any]:
    """The callable ``node._target_`` names; refused when it does not import."""
    target = node.get("_target_")
    if not isinstance(target, str) or not target:
        raise ConfigError(f"{key}._target_: expected a dotted class or function name, got {target!r}")
    try:
        return _locate(target)
    except Exception as exc:  # noqa: BLE001 - ImportError, AttributeError, a module's own import error
        raise ConfigError(f"{key}._target_: cannot import {target!r} ({type(exc).__name__})") from None


def _locate(path: str) -> Any:
    """``a.b.C``: the longest importable module prefix, then attributes (as Hydra finds a target, but
    without Hydra's error log: a user's class that does not import here is no error yet)."""
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        module = ".".join(parts[:cut])
        try:
            obj = importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name and not module.startswith(exc.name):
                raise  # the module exists but needs another that is missing: that is the error
            continue
        for name in parts[cut:]:
            obj = getattr(obj, name)
        return obj
    raise ModuleNotFoundError(f"no module {parts[0]!r}")


def check_keys(node: Any, key: str, must_import: bool = True) -> Callable[..., Any] | None:
    """Refuse a key the target's signature does not take; the target. ``must_import=False``: a target
    that does not import here (a user's own package, README "Add a feature extractor") passes, left
    to the run (which reports it in one line too)."""
    try:
        fn = target_of(node, key)
    except ConfigError:
        if must_import:
            raise
        return None
    try:
        params = list(inspect.signature(fn).parameters.values())
    except (TypeError, ValueError):  # a builtin without a signature: its constructor checks
        return fn
    if any(p.kind is p.VAR_KEYWORD for p in params):
        return fn
    names = [p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    for name in node:
        if str(name) not in HYDRA_KEYS and str(name) not in names:
            takes = ", ".join(n for n in names if n != "self") or "no arguments"
            raise ConfigError(f"{key}.{name}: unknown key; {getattr(fn, '__name__', fn)} takes {takes}")
    return fn


def _named(key: str, node: Any, message: str) -> str:
    """``key.<k>`` when the message names exactly one of the node's keys (or its alias), else ``key``."""
    words = message.lower()
    hits = {k for k in node if str(k) not in HYDRA_KEYS and re.search(rf"\b{re.escape(str(k))}\b", words)}
    hits |= {k for phrase, k in ALIASES.items() if phrase in words and k in node}
    return f"{key}.{hits.pop()}" if len(hits) == 1 else key


def check_built(node: Any, key: str, call: Callable[[Any], Any] | None = None) -> None:
    """Build ``node`` (and ``call`` what it built: a ``_partial_`` optimiser with dummy parameters) and
    refuse what its constructor refuses, in one line naming the key."""
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    check_keys(node, key)
    try:
        built = instantiate(node)
        if call is not None:
            call(built)
    except UserError as exc:
        raise ConfigError(one_line(exc)) from None
    except InstantiationException as exc:
        cause = exc.__cause__ or exc
        if isinstance(cause, UserError):
            raise ConfigError(one_line(cause)) from None
        raise ConfigError(f"{_named(key, node, str(cause))}: {one_line(cause)}") from None
    except Exception as exc:  # noqa: BLE001 - whatever the constructor raises is the value's fault
        raise ConfigError(f"{_named(key, node, str(exc))}: {one_line(exc)}") from None


def _dummy_params() -> list[Any]:
    import torch

    return [torch.nn.Parameter(torch.zeros(1))]


def check_optimizer(node: Any, key: str) -> None:
    """``<model>.module.optimizer``: a ``_partial_`` optimiser, called as the module calls it."""
    if node is None:
        raise ConfigError(f"{key}: expected an optimiser config (_target_, _partial_: true), got null")
    if not isinstance(node, dict):
        raise ConfigError(f"{key}: expected an optimiser config (_target_, _partial_: true), got {node!r}")
    check_built(node, key, call=lambda make: make(params=_dummy_params()))


def check_scheduler(node: Any, key: str) -> None:
    """``<model>.module.scheduler``: null, or a ``_partial_`` scheduler called with an optimiser."""
    if node is None:
        return
    if not isinstance(node, dict):
        raise ConfigError(f"{key}: expected a scheduler config or null, got {node!r}")
    import torch

    check_built(node, key, call=lambda make: make(optimizer=torch.optim.SGD(_dummy_params(), lr=0.1)))


def check_object(node: Any, key: str) -> None:
    """A component built as it is (a loss, a miner): null or a ``_target_`` node that builds."""
    if node is None:
        return
    if not isinstance(node, dict) or "_target_" not in node:
        raise ConfigError(f"{key}: expected a config with a _target_, got {node!r}")
    check_built(node, key)
