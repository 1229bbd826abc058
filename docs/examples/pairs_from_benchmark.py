"""Write a ``pairs`` folder (t0/, t1/, mask/, train/) from a format-v1 benchmark: a stand-in for your photos.

    python docs/examples/pairs_from_benchmark.py BENCHMARK OUT

t0 = each query's GT reference, t1 = the query, mask = white inside its annotated regions, train =
the benchmark's train images. Used by the README's "Use your own data" with the synthetic benchmark.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import cv2
import numpy as np

from lcdicd_zoo.data import load_benchmark
from lcdicd_zoo.data.masks import region_mask


def main(src: str, dst: str) -> None:
    bench, out = load_benchmark(src), Path(dst)
    for folder in ("t0", "t1", "mask", "train"):
        (out / folder).mkdir(parents=True, exist_ok=True)
    for q in bench.by_role("query"):
        stem = f"pair_{q.id:04d}"
        shutil.copyfile(bench.path_of(bench.reference_of(q.id)), out / "t0" / f"{stem}.png")
        shutil.copyfile(bench.path_of(q), out / "t1" / f"{stem}.png")
        mask = np.zeros((q.height, q.width), bool)
        for a in bench.annotations_of(q.id):
            mask |= region_mask(a.segmentation, a.bbox, q.height, q.width)
        cv2.imwrite(str(out / "mask" / f"{stem}.png"), mask.astype(np.uint8) * 255)
    for t in bench.by_role("train"):
        shutil.copyfile(bench.path_of(t), out / "train" / Path(t.file_name).name)
    print(f"{out}: {len(bench.by_role('query'))} pairs, {len(bench.by_role('train'))} train images")


if __name__ == "__main__":
    main(*sys.argv[1:3])
