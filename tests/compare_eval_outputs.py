"""Compare two ``eval`` output folders, ignoring what legitimately differs between runs.

Run: ``python tests/compare_eval_outputs.py BEFORE AFTER``; exit status 0 when they match.

Ignored: timings (keys ending in ``_s`` or ``_ms_per_query``, everything under ``timings``, the
"Time" table in ``report.md`` and ``metrics.json``), paths that embed the run folder (``root``,
``output_dir``) and ``eval.log`` (time stamps). Tables, CSVs and PNGs must match byte for byte. A
helper for refactors, not a test: it needs two full eval runs.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

_EXACT = ("table_b.csv", "table_b.md", "per_object.csv")
_TIME_TABLE = "Time"
_PATH_KEYS = {"root", "output_dir"}


def _is_timing(key: str) -> bool:
    return key == "timings" or key.endswith("_s") or key.endswith("_ms_per_query")


def _strip(value: Any, run_dirs: tuple[str, ...]) -> Any:
    if isinstance(value, dict):
        return {
            k: _strip(v, run_dirs)
            for k, v in value.items()
            if not _is_timing(k) and k not in _PATH_KEYS and k != _TIME_TABLE
        }
    if isinstance(value, list):
        return [_strip(v, run_dirs) for v in value]
    if isinstance(value, str) and any(d in value for d in run_dirs):
        return "<run dir>"
    return value


def _report_without_time(text: str) -> str:
    # report.md is the tables' Markdown joined by blank lines; the "Time" table holds only timings.
    blocks = text.split("\n\n**")
    return "\n\n**".join(b for b in blocks if not b.lstrip("*").startswith(f"{_TIME_TABLE}**"))


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


def compare(before: Path, after: Path) -> list[str]:
    """Differences between two eval output folders (empty when they match)."""
    problems = []
    files = _files(before)
    if files != _files(after):
        only = sorted(set(files) ^ set(_files(after)))
        problems.append(f"file lists differ in {len(only)} files, e.g. {only[:5]}")
    for name in [*_EXACT, *(f for f in files if f.endswith(".png") and not f.startswith("artefacts/"))]:
        if not (after / name).is_file():
            continue
        if (before / name).read_bytes() != (after / name).read_bytes():
            problems.append(f"{name} differs")
    report = [_report_without_time((d / "report.md").read_text(encoding="utf-8")) for d in (before, after)]
    if report[0] != report[1]:
        problems.append("report.md differs (outside the Time table)")
    run_dirs = (str(before), str(after))
    metrics = [_strip(json.loads((d / "metrics.json").read_text()), run_dirs) for d in (before, after)]
    if metrics[0] != metrics[1]:
        keys = [k for k in metrics[0] if metrics[0].get(k) != metrics[1].get(k)]
        problems.append(f"metrics.json differs (timings and paths dropped) under {keys}")
    return problems


if __name__ == "__main__":
    problems = compare(Path(sys.argv[1]), Path(sys.argv[2]))
    print("\n".join(problems) or "identical (timings and run-folder paths ignored)")
    sys.exit(1 if problems else 0)
