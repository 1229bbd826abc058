"""N evals started together on one empty cache: every one succeeds, with byte-identical tables.

    python benchmarks/concurrent_evals.py                      # 1, 2 and 4 processes, the tiny preset
    python benchmarks/concurrent_evals.py --procs 2 --args data=synthetic_tiny eval.db_size=all

For each N: a fresh cache, N ``python -m lcdicd_zoo eval`` processes started at once; prints each
process's exit code and wall time, the time until the last one ended, whether ``table_b.csv``,
``table_b.md`` and ``per_object.csv`` are byte-identical across processes (and to the 1-process run),
how many processes logged that they waited for another's build, and whether the cache holds one
complete entry per kind and no temporary. ``tests/test_concurrency.py`` checks the same with small models.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TABLES = ("table_b.csv", "table_b.md", "per_object.csv")
DEFAULT_ARGS = ["data=synthetic_tiny", "eval.db_size=all"]
QUIET = ["eval.progress=false", "eval.n_overlays=0", "trainer.enable_progress_bar=false"]


def run_group(n: int, args: list[str], root: Path) -> dict:
    cache = root / "cache"
    env = {**os.environ, "LCDICD_ZOO_CACHE": str(cache)}
    start = time.perf_counter()
    procs = []
    for i in range(n):
        cmd = [sys.executable, "-m", "lcdicd_zoo", "eval", *args, *QUIET, f"hydra.run.dir={root / f'run{i}'}"]
        log = open(root / f"run{i}.log", "w")  # noqa: SIM115 - closed below
        procs.append((subprocess.Popen(cmd, cwd=root, env=env, stdout=log, stderr=subprocess.STDOUT), log, i))
    ends = []
    for proc, log, _ in procs:
        proc.wait()
        ends.append(time.perf_counter() - start)
        log.close()
    total = time.perf_counter() - start
    logs = [(root / f"run{i}.log").read_text() for i in range(n)]
    outputs = [root / f"run{i}" for i in range(n)]
    tables = {t: {d.joinpath(t).read_bytes() for d in outputs if d.joinpath(t).exists()} for t in TABLES}
    temporary = [p for p in cache.rglob("*") if p.is_dir() and (".tmp" in p.name or p.suffix == ".partial")]
    return {
        "codes": [p.returncode for p, _, _ in procs],
        "times": ends,
        "total": total,
        "identical": all(len(v) == 1 for v in tables.values()),
        "tables": {k: next(iter(v)) if len(v) == 1 else None for k, v in tables.items()},
        "waited": sum("another process is building" in text for text in logs),
        "tracebacks": sum("Traceback" in text for text in logs),
        "leftovers": temporary,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--procs", type=int, nargs="+", default=[1, 2, 4])
    parser.add_argument("--args", nargs="*", default=DEFAULT_ARGS, help="eval overrides")
    ns = parser.parse_args()
    reference = None
    print(f"eval {' '.join(ns.args)}; load {os.getloadavg()[0]:.1f} at start")
    columns = ["processes", "exit codes", "per-process s", "all done s", "tables identical", "= 1-process"]
    columns += ["waited", "tracebacks", "temporaries left"]
    print("| " + " | ".join(columns) + " |\n|" + " --- |" * len(columns))
    for n in ns.procs:
        with tempfile.TemporaryDirectory(prefix=f"concurrent{n}-") as tmp:
            r = run_group(n, ns.args, Path(tmp))
        if reference is None and r["identical"]:
            reference = r["tables"]
        same = "yes" if r["identical"] and r["tables"] == reference else "no"
        times = " / ".join(f"{t:.0f}" for t in r["times"])
        identical = "yes" if r["identical"] else "NO"
        cells = [n, r["codes"], times, f"{r['total']:.0f}", identical, same]
        cells += [r["waited"], r["tracebacks"], len(r["leftovers"])]
        print("| " + " | ".join(map(str, cells)) + " |", flush=True)


if __name__ == "__main__":
    main()
