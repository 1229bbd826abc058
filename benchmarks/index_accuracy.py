"""The effect of each map index on LCD-ICD's accuracy: one eval per index, same queries and databases.

    python benchmarks/index_accuracy.py                                    # default benchmark, whole map
    python benchmarks/index_accuracy.py --indexes exact faiss_hnsw --args data=synthetic_tiny

Each index runs ``python -m lcdicd_zoo eval methods=[lcdicd] index=<name> eval.db_size=all`` plus
``--args`` (the map features come from the cache after the first run). Prints one Markdown row per
index: top-X accuracy at every X and theta, LCD recall@1/5/10, pixel AUROC, LCD and ICD ms per query,
and how many queries' top-1 hypothesis and LoC maps differ from the first index's (``exact`` by
default, which is bit-identical to ``dense``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

DEFAULT_INDEXES = ["exact", "faiss_flat", "faiss_ivf", "faiss_ivfpq", "faiss_hnsw"]


def run(index: str, args: list[str], out: Path) -> dict:
    cmd = [sys.executable, "-m", "lcdicd_zoo", "eval", "methods=[lcdicd]", f"index={index}",
           "eval.db_size=all", "eval.progress=false", "eval.n_overlays=0", "eval.save_loc=true",
           *args, f"hydra.run.dir={out}"]  # fmt: skip
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode:
        sys.exit(f"{' '.join(cmd)} failed:\n{done.stderr[-3000:]}")
    return json.loads((out / "metrics.json").read_text())


def locs(out: Path) -> dict[str, np.ndarray]:
    files = sorted(out.rglob("*.npz"))
    return {k: v for f in files for k, v in np.load(f).items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--indexes", nargs="+", default=DEFAULT_INDEXES)
    parser.add_argument("--args", nargs="*", default=[], help="more eval overrides")
    ns = parser.parse_args()
    print(f"eval methods=[lcdicd] eval.db_size=all {' '.join(ns.args)}; load {os.getloadavg()[0]:.1f}")
    rows, header, first = [], None, None
    with tempfile.TemporaryDirectory(prefix="index-accuracy-") as tmp:
        for index in ns.indexes:
            out = Path(tmp) / index
            m = run(index, ns.args, out)["methods"]["lcdicd"]
            acc, lcd, t = m["topx"]["accuracy"], m["lcd"], m["timings"]
            cols = [f"X{x} θ{th}" for x in acc for th in acc[x]]
            header = header or ["index", *cols, "R@1", "R@5", "R@10", "AUROC", "LCD ms", "ICD ms"]
            loc = locs(out)
            if first is None:
                first = loc
            changed = sum(not np.array_equal(loc[k], first.get(k)) for k in loc)
            row = [index, *(f"{acc[x][th]:.1f}" for x in acc for th in acc[x])]
            row += [f"{lcd['recall_at'][k]:.1f}" for k in ("1", "5", "10")]
            row += [f"{m['pixels']['auroc']:.3f}"]
            row += [f"{t['stage_ms_per_query/lcd']:.1f}", f"{t['stage_ms_per_query/icd']:.1f}"]
            rows.append((row, changed, len(loc)))
    print("| " + " | ".join([*header, "LoC maps ≠ first"]) + " |")
    print("|" + " --- |" * (len(header) + 1))
    for row, changed, total in rows:
        print("| " + " | ".join([*row, f"{changed} / {total}"]) + " |")


if __name__ == "__main__":
    main()
