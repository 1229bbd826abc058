"""Errors that are the user's to fix: the CLI prints them as one clear message, without a traceback."""

from __future__ import annotations


class UserError(Exception):
    """Bad input or configuration; the message says what is wrong and where."""


class ConfigError(UserError, ValueError):
    """A configuration value that cannot be used."""


class CacheError(UserError):
    """A cache entry that cannot be used as it is (damaged, and ``cache_on_mismatch=refuse``)."""
