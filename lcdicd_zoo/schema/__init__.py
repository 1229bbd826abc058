"""Typed configs: a schema per command, checked before any work (docs/architecture.md §3).

``validate(command, cfg)`` refuses a wrong type, range, path or device with one line naming the key:
``eval.db_size: expected a positive int or 'all', got 'abc'``. Shipped components are checked by
their ``_target_``; a user's own component configs pass through to their constructors.
"""

from lcdicd_zoo.schema.commands import SCHEMAS, validate

__all__ = ["SCHEMAS", "validate"]
