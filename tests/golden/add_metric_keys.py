"""Add the keys a change introduced to the golden tiny eval's ``metrics.json``, changing no old key.

Run from the checkout: ``python tests/golden/add_metric_keys.py [CACHE]``. It runs the tiny eval of
``tests/test_no_behaviour_change.py`` in a temporary folder (models from the cache folder CACHE when
given, e.g. one a previous run filled: training is deterministic; else from an empty one), checks
that ``table_b.csv``, ``table_b.md`` and ``per_object.csv`` are still byte-identical to the golden
ones, that every key of the golden ``metrics`` is in the fresh run with the same value, and only
then writes the golden back with the fresh run's new keys added (and records which in ``added_keys``).
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "tiny_eval"
sys.path[:0] = [str(HERE.parent), str(HERE.parents[1])]


def merge(old: Any, new: Any, path: str, added: list[str]) -> Any:
    """``old`` with the keys only ``new`` has; any old value that differs stops the script."""
    if isinstance(old, dict):
        if not isinstance(new, dict):
            raise SystemExit(f"{path or '/'}: was an object, now {type(new).__name__}")
        out = {}
        for k, v in old.items():
            if k not in new:
                raise SystemExit(f"{path}/{k}: key gone from the fresh run")
            out[k] = merge(v, new[k], f"{path}/{k}", added)
        for k in sorted(set(new) - set(old)):
            out[k] = new[k]
            added.append(f"{path}/{k}")
        return out
    if old != new:
        raise SystemExit(f"{path}: changed from {old!r} to {new!r}")
    return old


def main() -> None:
    from compare_eval_outputs import _strip  # noqa: F401  (same stripping as the test)
    from helpers import compose
    from test_no_behaviour_change import EXACT, _comparable

    from lcdicd_zoo.commands.eval import run as run_eval

    golden = json.loads((GOLDEN / "metrics.json").read_text())
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["LCDICD_ZOO_CACHE"] = sys.argv[1] if len(sys.argv) > 1 else str(Path(tmp) / "cache")
        out = Path(tmp) / "run"
        cfg = compose(
            "eval", ["data=synthetic_tiny", "eval.db_size=all", "eval.progress=false", f"output_dir={out}"]
        )
        run_eval(cfg)
        for name in EXACT:
            if (out / name).read_bytes() != (GOLDEN / name).read_bytes():
                raise SystemExit(f"{name} differs from the golden one: not a change that only adds keys")
        fresh = _comparable(json.loads((out / "metrics.json").read_text()), out)
    old = dict(golden["metrics"])
    generated = old["benchmark"].get("generated")  # not compared by the test (cache-dependent)
    fresh["benchmark"].setdefault("generated", generated)
    added: list[str] = []
    golden["metrics"] = merge(old, fresh, "", added)
    golden["added_keys"] = sorted({*golden.get("added_keys", []), *added})
    (GOLDEN / "metrics.json").write_text(json.dumps(golden, indent=1, sort_keys=True) + "\n")
    print(f"added {len(added)} keys:\n" + "\n".join(added))


if __name__ == "__main__":
    main()
