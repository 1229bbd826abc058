"""The method registry: names that ``eval methods=[...]`` accepts."""

from __future__ import annotations

from lcdicd_zoo.registry import Registry

METHODS: Registry[type] = Registry("method")

#: the modules that define (and register) the built-in methods, imported by ``list_methods``
BUILTIN_MODULES = (
    "lcdicd_zoo.methods.sanity",
    "lcdicd_zoo.models.ae_baseline.detector",
    "lcdicd_zoo.models.lcdicd.detector",
)


def list_methods(pattern: str = "*") -> list[str]:
    """Registered method names matching an fnmatch ``pattern``."""
    import importlib

    for module in BUILTIN_MODULES:
        importlib.import_module(module)
    return METHODS.names(pattern)
