"""Record the golden tiny eval's bytes for this machine, after checking them against the reference.

Run from the checkout: ``python tests/golden/record_machine.py [--check] [CACHE]``. It runs the tiny
eval of tests/test_no_behaviour_change.py in a temporary folder (models from the cache folder CACHE
when given, else from an empty one: use an empty one to record, since a record promises what a fresh
run gives), compares it with the reference in ``tests/golden/tiny_eval/`` within the tolerance of
tests/golden_tiny_eval.py, prints the largest deviations, and, unless ``--check``, writes
``tests/golden/tiny_eval/machines/<vendor>-<hash>.json``: this machine's key (CPU kernels, packages,
threads), the three files' sha256 and the comparable metrics. A run beyond the tolerance writes nothing.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE.parents[1])]


def largest_deviations(got: object, want: object, where: str = "", out: list | None = None) -> list:
    """(abs deviation, path) of every number that differs at all, for the printout."""
    out = [] if out is None else out
    if isinstance(want, dict) and isinstance(got, dict):
        for k in want:
            if k in got:
                largest_deviations(got[k], want[k], f"{where}/{k}", out)
    elif isinstance(want, list) and isinstance(got, list):
        for i, (g, w) in enumerate(zip(got, want, strict=False)):
            largest_deviations(g, w, f"{where}[{i}]", out)
    elif isinstance(want, (int, float)) and isinstance(got, (int, float)) and not isinstance(want, bool):
        if got != want:
            out.append((abs(got - want), where))
    return out


def main() -> None:
    import torch  # noqa: F401  (imported before the eval, as in the test)
    from golden_tiny_eval import (
        EXACT,
        GOLDEN,
        comparable,
        describe,
        key_here,
        record_path,
        reference,
        reference_differences,
        reference_metrics,
        run_tiny_eval,
        sha256,
    )

    args = [a for a in sys.argv[1:] if a != "--check"]
    check_only = "--check" in sys.argv[1:]
    ref = reference()
    key = key_here(ref)
    if key["packages"] != ref["packages"]:
        raise SystemExit(f"the reference was made with {ref['packages']}; here {key['packages']}")
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["LCDICD_ZOO_CACHE"] = args[0] if args else str(Path(tmp) / "cache")
        out = Path(tmp) / "run"
        run_tiny_eval(out)
        files = {name: sha256(out / name) for name in EXACT}
        texts = {name: (out / name).read_text(encoding="utf-8") for name in EXACT}
        metrics = comparable(json.loads((out / "metrics.json").read_text()), out)
    problems = reference_differences(texts, metrics)
    same_files = [n for n in EXACT if files[n] == sha256(GOLDEN / n)]
    deviations = sorted(largest_deviations(metrics, reference_metrics()), reverse=True)
    print(f"machine: {describe(key)}")
    print(f"files byte-identical to the reference: {same_files or 'none'}")
    print(f"metrics.json numbers that differ at all: {len(deviations)}; the largest:")
    for dev, where in deviations[:8]:
        print(f"  {dev:.3g}  {where}")
    if problems:
        raise SystemExit(
            f"{len(problems)} differences beyond the tolerance, e.g.\n" + "\n".join(problems[:20])
        )
    print("within the tolerance of the reference")
    if check_only:
        return
    record = {
        **key,
        "files": files,
        "metrics": metrics,
        "made_by": "python tests/golden/record_machine.py (tests/golden_tiny_eval.py's eval, empty cache)",
    }
    path = record_path(key)
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
