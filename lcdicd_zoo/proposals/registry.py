"""The proposal registry: names of the object-proposal methods (image size -> boxes)."""

from __future__ import annotations

from lcdicd_zoo.registry import Registry

PROPOSALS: Registry[type] = Registry("proposal")


def list_proposals(pattern: str = "*") -> list[str]:
    """Registered proposal names matching an fnmatch ``pattern``."""
    import lcdicd_zoo.proposals  # noqa: F401 - registers the built-in proposals

    return PROPOSALS.names(pattern)
