"""Add the keys a change introduced to the golden tiny eval, changing no old key.

Run from the checkout on a machine with a record (tests/golden_tiny_eval.py):
``python tests/golden/add_metric_keys.py [CACHE]``. It runs the golden's tiny eval in a temporary folder
(models from the cache folder CACHE when given, e.g. one a previous run filled: training is
deterministic; else from an empty one), checks that ``table_b.csv``, ``table_b.md`` and
``per_object.csv`` are still byte-identical to this machine's record, that every key of the record's
``metrics`` is in the fresh run with the same value and every key of the reference's within the
tolerance, and only then writes the fresh run's new keys into both (and records which in the
reference's ``added_keys``).
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE.parents[1])]


def merge(old: Any, new: Any, path: str, added: list[str], same: Callable[[Any, Any], bool]) -> Any:
    """``old`` with the keys only ``new`` has; an old value that is not ``same`` stops the script."""
    if isinstance(old, dict):
        if not isinstance(new, dict):
            raise SystemExit(f"{path or '/'}: was an object, now {type(new).__name__}")
        out = {}
        for k, v in old.items():
            if k not in new:
                raise SystemExit(f"{path}/{k}: key gone from the fresh run")
            out[k] = merge(v, new[k], f"{path}/{k}", added, same)
        for k in sorted(set(new) - set(old)):
            out[k] = new[k]
            added.append(f"{path}/{k}")
        return out
    if not same(old, new):
        raise SystemExit(f"{path}: changed from {old!r} to {new!r}")
    return old


def main() -> None:
    from golden_tiny_eval import (
        EXACT,
        GOLDEN,
        comparable,
        differences,
        record_here,
        reference,
        run_tiny_eval,
        sha256,
    )

    golden = reference()
    path, record = record_here(golden)
    if record is None:
        raise SystemExit(
            "no golden record for this machine: run tests/golden/record_machine.py on main first"
        )
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["LCDICD_ZOO_CACHE"] = sys.argv[1] if len(sys.argv) > 1 else str(Path(tmp) / "cache")
        out = Path(tmp) / "run"
        run_tiny_eval(out)
        for name in EXACT:
            if sha256(out / name) != record["files"][name]:
                raise SystemExit(f"{name} differs from {path.name}: not a change that only adds keys")
        fresh = comparable(json.loads((out / "metrics.json").read_text()), out)
    added: list[str] = []
    record["metrics"] = merge(record["metrics"], fresh, "", added, lambda old, new: old == new)
    old = dict(golden["metrics"])
    fresh["benchmark"].setdefault("generated", old["benchmark"].get("generated"))  # cache-dependent
    golden["metrics"] = merge(old, fresh, "", [], lambda old, new: not differences(new, old))
    golden["added_keys"] = sorted({*golden.get("added_keys", []), *added})
    (GOLDEN / "metrics.json").write_text(json.dumps(golden, indent=1, sort_keys=True) + "\n")
    path.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    print(f"added {len(added)} keys:\n" + "\n".join(added))


if __name__ == "__main__":
    main()
