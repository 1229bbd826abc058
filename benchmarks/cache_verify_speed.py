"""Time what verifying the cache costs one ``eval`` (a script, outside the package).

Run from a checkout, after the same ``eval`` has filled the cache once:
``python benchmarks/cache_verify_speed.py [hydra overrides of eval]`` (default: the default preset,
the default methods). It runs that eval in-process with every cache check timed: the verification of
each entry it loads (``lcdicd_zoo.store.verify_entry``: the synthetic benchmark's files through the
stat index, the models' and map features' files hashed in full) and the benchmark's content hash
(``lcdicd_zoo.data.content.content_digest``). Prints each call and the total against the eval's.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from hydra import compose, initialize_config_dir

import lcdicd_zoo.data.content as content
import lcdicd_zoo.data.source as source
import lcdicd_zoo.store.publish as publish
import lcdicd_zoo.training.cached_fit as cached_fit
from lcdicd_zoo.cli import config_dir
from lcdicd_zoo.commands.eval import run

CALLS: list[tuple[str, float]] = []


def timed(name: str, fn):
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            what = args[0].root if name == "content_digest" else Path(args[0])
            CALLS.append((f"{name}({what.parent.name}/{what.name})", time.perf_counter() - t0))

    return wrapper


def main(overrides: list[str]) -> None:
    publish.verify_entry = timed("verify_entry", publish.verify_entry)
    cached_fit.verify_entry = timed("verify_entry", cached_fit.verify_entry)
    digest = timed("content_digest", content.content_digest)
    source.content_digest = digest
    content.content_digest = digest  # data.content.benchmark_fingerprint (the model keys) calls it there
    with tempfile.TemporaryDirectory() as out, initialize_config_dir(str(config_dir()), version_base="1.3"):
        cfg = compose("eval", [*overrides, f"output_dir={out}", "eval.progress=false", "eval.n_overlays=0"])
        t0 = time.perf_counter()
        run(cfg)
        total = time.perf_counter() - t0
    totals: dict[str, list[float]] = {}
    for name, seconds in CALLS:
        totals.setdefault(name, []).append(seconds)
    for name, times in totals.items():
        print(f"{name}: {sum(times):.3f} s ({len(times)} call{'s' if len(times) > 1 else ''})")
    spent = sum(s for _, s in CALLS)
    print(f"cache verification: {spent:.3f} s of this eval's {total:.1f} s ({100 * spent / total:.1f} %)")


if __name__ == "__main__":
    main(sys.argv[1:])
