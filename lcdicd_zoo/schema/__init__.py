"""Typed configs: a schema per command, checked before any work (docs/architecture.md §3).

``validate(command, cfg)`` refuses a wrong type, range, path or device with one line naming the key:
``eval.db_size: expected a positive int or 'all', got 'abc'``. A component node is checked by its
``_target_``'s constructor (its annotations are the schema: ``schema/components.py``), a user's own too.
"""

from lcdicd_zoo.schema.commands import SCHEMAS, validate

__all__ = ["SCHEMAS", "validate"]
