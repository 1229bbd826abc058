"""The fusion and pooling registries: OPR ranks -> per-hypothesis LoC maps, and hypotheses -> one map."""

from __future__ import annotations

from lcdicd_zoo.registry import Registry

FUSIONS: Registry[type] = Registry("fusion")
POOLINGS: Registry[type] = Registry("pooling")


def list_fusions(pattern: str = "*") -> list[str]:
    """Registered fusion rule names matching an fnmatch ``pattern``."""
    import lcdicd_zoo.fusion  # noqa: F401 - registers the built-in rules

    return FUSIONS.names(pattern)


def list_poolings(pattern: str = "*") -> list[str]:
    """Registered hypothesis-pooling names matching an fnmatch ``pattern``."""
    import lcdicd_zoo.fusion  # noqa: F401 - registers the built-in poolings

    return POOLINGS.names(pattern)
