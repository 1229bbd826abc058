"""The schema checker: Python type hints plus the markers of ``lcdicd_zoo.markers``, checked against a config.

A type says what a key may hold: ``int``, ``float`` (an int or a float), ``bool``, ``str``, ``None``,
``Literal[...]``, ``list[...]`` / ``Sequence[...]`` / ``tuple[X, ...]`` (a list in the config),
``Mapping[...]``, unions (``X | Y``), a nested dataclass or ``TypedDict`` (a node of those keys), or
``Any`` (not checked). ``Annotated[T, marker, ...]`` adds a condition: a range (``Min``, ``Max``), a
length (``Len``), a limit (``Limit``), a condition of its own (``Rule``), a check that walks the value
itself (``Custom``) or a named check of preflight (``Check``). A node with a ``_target_`` is checked by
its own target's constructor whatever the annotation around it says (``schema/components.py``); any other
class (a protocol, ``Callable``) asks for such a node. A dataclass with ``OPEN = True`` allows keys it does
not list (Trainer arguments). :func:`check` raises one :class:`ConfigError` that names the key, says what
was expected, and shows what it got. OmegaConf's structured configs have no unions ("a positive int or
'all'") and no ranges, hence this small checker.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import types
import typing
from collections.abc import Callable, Mapping
from typing import Annotated, Any, Literal, Union

from lcdicd_zoo.errors import ConfigError
from lcdicd_zoo.markers import Check, Custom, Len, Limit, Max, Min, Rule

__all__ = ["Check", "Custom", "Len", "Limit", "Max", "Min", "Rule", "check", "check_node", "describe"]

MISSING = object()
#: container types a config's list stands for
SEQUENCES = (list, tuple, collections.abc.Sequence)
MAPPINGS = (dict, Mapping, collections.abc.MutableMapping)


def _is_target_node(value: Any) -> bool:
    return isinstance(value, Mapping) and "_target_" in value


def _own_check(tp: Any) -> bool:
    """Whether ``tp`` carries a check of its own (a ``Custom`` or ``Check`` marker) that judges a
    ``_target_`` node itself (an optimiser built on a dummy parameter, a command's component field)."""
    while typing.get_origin(tp) is Annotated:
        if any(isinstance(m, (Custom, Check)) for m in typing.get_args(tp)[1:]):
            return True
        tp = typing.get_args(tp)[0]
    return False


def _is_sequence(tp: Any) -> bool:
    return typing.get_origin(tp) in SEQUENCES


def _item(tp: Any) -> Any:
    args = typing.get_args(tp)
    return args[0] if args else Any


def _is_plain_class(tp: Any) -> bool:
    """A class the config cannot hold as a value (a component, a protocol, a DictConfig): a node."""
    return isinstance(tp, type) and tp not in (int, float, bool, str, type(None), list, tuple, dict)


def _name(tp: Any) -> str:
    return {int: "int", float: "number", bool: "bool", str: "string", type(None): "null"}.get(tp, str(tp))


def _range_words(meta: list[Any], noun: str) -> str:
    lo = next((m for m in meta if isinstance(m, Min)), None)
    hi = next((m for m in meta if isinstance(m, Max)), None)
    if noun == "int" and hi is None and lo is not None and not lo.open:
        if lo.bound == 1:
            return "a positive int"
        if lo.bound == 0:
            return "a non-negative int"
    if lo is None and hi is None:
        return f"an {noun}" if noun == "int" else f"a {noun}"
    left = "(" if lo is not None and lo.open else "["
    right = ")" if hi is not None and hi.open else "]"
    lo_s = _num(lo.bound) if lo is not None else "-inf"
    hi_s = _num(hi.bound) if hi is not None else "inf"
    article = "an" if noun == "int" else "a"
    return f"{article} {noun} in {left}{lo_s}, {hi_s}{right}"


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else f"{x:g}"


def describe(tp: Any) -> str:
    """What a value of type ``tp`` is, in words: "a positive int or 'all'"."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if tp is Any:
        return "anything"
    if origin is Annotated:
        base, meta = args[0], list(args[1:])
        rules = [m for m in meta if isinstance(m, Rule) and m.what]
        if rules:
            return rules[0].what
        if base in (int, float):
            return _range_words(meta, "int" if base is int else "number")
        if _is_sequence(base):
            n = next((m for m in meta if isinstance(m, Len)), Len())
            items = _plural(_item(base))
            if n.max == n.min:
                return f"a list of {n.min} {items}"
            return f"a {'non-empty ' if n.min == 1 and n.max is None else ''}list of {items}"
        return describe(base)
    if origin in (Union, types.UnionType):
        return " or ".join(describe(a) for a in args)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in args) if len(args) > 1 else repr(args[0])
    if origin in SEQUENCES:
        return f"a list of {_plural(_item(tp))}"
    mapping = origin in MAPPINGS or tp in MAPPINGS or isinstance(tp, type) and issubclass(tp, Mapping)
    if dataclasses.is_dataclass(tp) or typing.is_typeddict(tp) or mapping:
        return "a config node"
    if origin is collections.abc.Callable or _is_plain_class(tp):
        return "a config node with a _target_"
    return {int: "an int", float: "a number", bool: "true or false", str: "a string", type(None): "null"}.get(
        tp, _name(tp)
    )


def _plural(tp: Any) -> str:
    words = describe(tp)
    for article in ("a ", "an "):
        if words.startswith(article):
            words = words[len(article) :]
            break
    head, _, rest = words.partition(" in ")
    return (head + "s" if not head.endswith("s") else head) + (f" in {rest}" if rest else "")


def _fail(key: str, tp: Any, value: Any, reason: str = "") -> ConfigError:
    got = f"got {value!r}" if value is not MISSING else "the key is missing"
    return ConfigError(f"{key}: expected {describe(tp)}, {got}" + (f" ({reason})" if reason else ""))


def _matches(tp: Any, value: Any) -> bool:
    try:
        check(tp, value, "")
    except ConfigError:
        return False
    return True


def _over_limit(tp: Any, value: Any) -> bool:
    """Whether ``value`` fits ``tp`` but for a :class:`Limit`."""
    if typing.get_origin(tp) is not Annotated:
        return False
    base, *meta = typing.get_args(tp)
    limits = [m for m in meta if isinstance(m, Limit)]
    if not limits or isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    rest = [m for m in meta if not isinstance(m, Limit)]
    unlimited = Annotated[(base, *rest)] if rest else base
    return value > min(m.bound for m in limits) and _matches(unlimited, value)


def _kind_matches(tp: Any, value: Any) -> bool:
    """Whether ``value`` has the plain kind of ``tp`` (a string for a path rule, a dict for a node)."""
    while typing.get_origin(tp) is Annotated:
        meta = typing.get_args(tp)[1:]
        tp = typing.get_args(tp)[0]
        if any(isinstance(m, (Min, Max)) for m in meta):
            return False  # a number out of range: the union's own words say it best
    if dataclasses.is_dataclass(tp):
        return isinstance(value, Mapping)
    if tp in (str, dict):
        return isinstance(value, tp)
    return False


#: how a ``_target_`` node (``"component"``) and each named ``Check`` are checked: filled by
#: ``schema/components.py``, which imports this module (the checks need torch, Hydra or the cache)
HOOKS: dict[str, Callable[[Any, str], None]] = {}


def _run_check(marker: Check, value: Any, key: str) -> None:
    HOOKS[marker.name](value, key)


def check(tp: Any, value: Any, key: str) -> None:
    """Raise :class:`ConfigError` unless ``value`` (plain Python, from the config) fits ``tp``."""
    if _is_target_node(value) and not _own_check(tp):
        HOOKS["component"](value, key)  # its own target's constructor says what it takes
        return
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if tp is Any:
        return
    if origin is Annotated:
        base, meta = args[0], args[1:]
        named = [m for m in meta if isinstance(m, Check)]
        if named:
            for m in named:
                _run_check(m, value, key)
            return
        container = _is_sequence(base) and isinstance(value, list)
        if container or dataclasses.is_dataclass(base) or typing.is_typeddict(base) or base is Any:
            check(base, value, key)  # an item's or a key's own message
        elif not _matches(base, value):
            raise _fail(key, tp, value)
        for m in meta:
            if isinstance(m, Min) and (value < m.bound or (m.open and value == m.bound)):
                raise _fail(key, tp, value)
            if isinstance(m, Max) and (value > m.bound or (m.open and value == m.bound)):
                raise _fail(key, tp, value)
            if isinstance(m, Limit) and value > m.bound:
                raise ConfigError(
                    f"{key}: {value} is above the limit {_num(m.bound)} (a bound against typos that would "
                    "hang or run out of memory)"
                )
            if isinstance(m, Len) and (len(value) < m.min or (m.max is not None and len(value) > m.max)):
                raise _fail(key, tp, value)
            if isinstance(m, Custom):
                m.fn(value, key)
            if isinstance(m, Rule):
                reason = m.fn(value)
                if reason:
                    raise _fail(key, tp, value) if m.what else ConfigError(f"{key}: {reason}")
        return
    if origin in (Union, types.UnionType):
        if any(_matches(alt, value) for alt in args):
            return
        for alt in args:  # a size of the right kind above its limit: the limit's own message
            if _over_limit(alt, value):
                check(alt, value, key)
        for alt in args:  # an alternative of the right kind whose own condition fails says why
            if _kind_matches(alt, value):
                check(alt, value, key)
        raise _fail(key, tp, value)
    if origin is Literal:
        if not any(type(value) is type(a) and value == a for a in args):
            raise _fail(key, tp, value)
        return
    if origin in SEQUENCES or tp in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise _fail(key, tp, value)
        fixed = origin is tuple and args and args[-1] is not Ellipsis
        if fixed and len(value) != len(args):
            raise _fail(key, tp, value)
        for i, item in enumerate(value):
            check(args[i] if fixed else _item(tp), item, f"{key}[{i}]")
        return
    if dataclasses.is_dataclass(tp) or typing.is_typeddict(tp):
        check_node(tp, value, key)
        return
    if origin in MAPPINGS or tp in MAPPINGS or isinstance(tp, type) and issubclass(tp, Mapping):
        if not isinstance(value, Mapping):  # a DictConfig too: a node the component builds itself
            raise _fail(key, tp, value)
        if len(args) == 2:  # a bare dict or DictConfig is not walked: its component builds it
            for k, item in value.items():
                check(args[1], item, f"{key}.{k}")
        return
    if origin is collections.abc.Callable or _is_plain_class(tp):
        raise _fail(key, tp, value)  # a _target_ node was checked above: this is not one
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
            raise _fail(key, tp, value)
        return
    if tp is type(None):
        if value is not None:
            raise _fail(key, tp, value)
        return
    if isinstance(value, bool) and tp is not bool or not isinstance(value, tp):
        raise _fail(key, tp, value)


def _keys(schema: type) -> tuple[dict[str, Any], set[str]]:
    """A dataclass's or TypedDict's keys with their types, and those that may be left out."""
    hints = typing.get_type_hints(schema, include_extras=True)
    if typing.is_typeddict(schema):
        return hints, set(schema.__optional_keys__)
    fields = dataclasses.fields(schema)
    none = dataclasses.MISSING
    optional = {f.name for f in fields if f.default is not none or f.default_factory is not none}
    return {f.name: hints[f.name] for f in fields}, optional


def check_node(schema: type, node: Any, key: str) -> None:
    """Check a config node (a dict) against a schema dataclass or TypedDict: its keys, then its
    ``check_node`` hook."""
    if not isinstance(node, Mapping):
        raise _fail(key, schema, node)
    hints, optional = _keys(schema)
    prefix = f"{key}." if key else ""
    for name, tp in hints.items():
        value = node.get(name, MISSING)
        if value is MISSING:
            if name in optional:
                continue
            raise _fail(prefix + name, tp, MISSING)
        check(tp, value, prefix + name)
    if not getattr(schema, "OPEN", False):
        extra = sorted(str(k) for k in node if str(k) not in hints)
        if extra:
            known = ", ".join(sorted(hints))
            raise ConfigError(f"{prefix}{extra[0]}: unknown key; {key or 'the config'} has {known}")
    hook = getattr(schema, "check_node", None)
    if hook is not None:
        hook(node, key)
