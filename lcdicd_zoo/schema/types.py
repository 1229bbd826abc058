"""The schema language: Python type hints plus a few range and path markers, checked against a config.

A schema is a dataclass whose field annotations say what each key may hold: ``int``, ``float`` (an
int or a float), ``bool``, ``str``, ``None``, ``Literal[...]``, ``list[...]``, unions (``X | Y``), a
nested dataclass, or ``Any`` (not checked). ``Annotated[T, marker, ...]`` adds a condition: a range
(:class:`Min`, :class:`Max`), a length (:class:`Len`), a condition of its own (:class:`Rule`) or a
check that walks the value itself (:class:`Custom`). A
dataclass with ``OPEN = True`` allows keys it does not list (a user's own component configs, Trainer
arguments). :func:`check` walks a config against a schema and raises one :class:`ConfigError` that
names the key, says what was expected, and shows what it got. OmegaConf's structured configs have no
unions ("a positive int or 'all'") and no ranges, hence this small checker.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Union

from lcdicd_zoo.errors import ConfigError

MISSING = object()


@dataclass(frozen=True)
class Min:
    """``value >= bound`` (``open=True``: ``>``)."""

    bound: float
    open: bool = False


@dataclass(frozen=True)
class Max:
    """``value <= bound`` (``open=True``: ``<``)."""

    bound: float
    open: bool = False


@dataclass(frozen=True)
class Limit:
    """``value <= bound``, a generous limit on a size a user types (against typos that would hang or run
    out of memory), left out of the type's words: ``eval.db_size: 20000000 is above the limit 10000000``."""

    bound: float


@dataclass(frozen=True)
class Len:
    """A list of ``min`` to ``max`` items."""

    min: int = 1
    max: int | None = None


@dataclass(frozen=True)
class Custom:
    """A check that walks the value itself: ``fn(value, key)`` raises :class:`ConfigError` naming the key."""

    fn: Callable[[Any, str], None]


@dataclass(frozen=True)
class Rule:
    """Any other condition: ``fn(value)`` returns None when it holds, else the reason (a short phrase)."""

    fn: Callable[[Any], str | None]
    what: str = ""  # what a value must be, for the message ("an odd int")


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
        if typing.get_origin(base) is list:
            n = next((m for m in meta if isinstance(m, Len)), Len())
            items = _plural(typing.get_args(base)[0])
            if n.max == n.min:
                return f"a list of {n.min} {items}"
            return f"a {'non-empty ' if n.min == 1 and n.max is None else ''}list of {items}"
        return describe(base)
    if origin in (Union, types.UnionType):
        return " or ".join(describe(a) for a in args)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in args) if len(args) > 1 else repr(args[0])
    if origin is list:
        return f"a list of {_plural(args[0])}"
    if dataclasses.is_dataclass(tp):
        return "a config node"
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


def check(tp: Any, value: Any, key: str) -> None:
    """Raise :class:`ConfigError` unless ``value`` (plain Python, from the config) fits ``tp``."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if tp is Any:
        return
    if origin is Annotated:
        base, meta = args[0], args[1:]
        container = typing.get_origin(base) is list and isinstance(value, list)
        if container or dataclasses.is_dataclass(base) or base is Any:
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
    if origin is list:
        if not isinstance(value, list):
            raise _fail(key, tp, value)
        for i, item in enumerate(value):
            check(args[0], item, f"{key}[{i}]")
        return
    if dataclasses.is_dataclass(tp):
        check_node(tp, value, key)
        return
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


def check_node(schema: type, node: Any, key: str) -> None:
    """Check a config node (a dict) against a schema dataclass: its keys, then its ``check_node`` hook."""
    if not isinstance(node, Mapping):
        raise _fail(key, schema, node)
    hints = typing.get_type_hints(schema, include_extras=True)
    names = [f.name for f in dataclasses.fields(schema)]
    prefix = f"{key}." if key else ""
    for name in names:
        value = node.get(name, MISSING)
        if value is MISSING:
            field = next(f for f in dataclasses.fields(schema) if f.name == name)
            if field.default is not dataclasses.MISSING or field.default_factory is not dataclasses.MISSING:
                continue
            raise _fail(prefix + name, hints[name], MISSING)
        check(hints[name], value, prefix + name)
    if not getattr(schema, "OPEN", False):
        extra = sorted(str(k) for k in node if str(k) not in names)
        if extra:
            known = ", ".join(sorted(names))
            raise ConfigError(f"{prefix}{extra[0]}: unknown key; {key or 'the config'} has {known}")
    hook = getattr(schema, "check_node", None)
    if hook is not None:
        hook(node, key)
