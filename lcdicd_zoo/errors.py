"""Errors that are the user's to fix: the CLI prints them as one clear message, without a traceback."""

from __future__ import annotations

import re


class UserError(Exception):
    """Bad input or configuration; the message says what is wrong and where."""


class ConfigError(UserError, ValueError):
    """A configuration value that cannot be used."""


class DataError(UserError, ValueError):
    """A valid benchmark that lacks what a component learns from (no train images, no train pairs)."""


class CacheError(UserError):
    """A cache entry that cannot be used as it is (damaged, and ``cache_on_mismatch=refuse``)."""


def load_refusal(exc: BaseException) -> str:
    """One line for a file ``torch.load(..., weights_only=True)`` refused: the pickled global it names
    (code that a pickle would have run: never loaded), else the exception's type and first line."""
    found = re.search(r"GLOBAL (\S+)", str(exc))
    if found:
        return f"it holds a pickled object ({found.group(1)}), which is never loaded (weights_only=True)"
    first = next((line.strip() for line in str(exc).splitlines() if line.strip()), "")
    return f"{type(exc).__name__}: {first}" if first else type(exc).__name__
