"""The method registry: names that ``eval methods=[...]`` accepts."""

from __future__ import annotations

from lcdicd_zoo.registry import Registry

METHODS: Registry[type] = Registry("method")


def list_methods(pattern: str = "*") -> list[str]:
    """Registered method names matching an fnmatch ``pattern``."""
    import lcdicd_zoo.methods  # noqa: F401 - registers the built-in methods

    return METHODS.names(pattern)
