"""Write an ``A/ B/ label/ list/`` folder (the LEVIR-CD / WHU-CD layout of BIT-CD and open-cd) from a
format-v1 benchmark with train pairs: a stand-in for a public change-detection dataset.

    python docs/examples/levir_from_benchmark.py BENCHMARK OUT

A = the earlier image, B = the later one, label = white inside the changed regions (the query rule:
segmentation where given, else boxes). ``list/test.txt``: every query with its GT reference;
``list/train.txt`` and ``list/val.txt``: **one** train pair per train place (its first by id; every
fourth of them in val), so no place repeats among the train images and no train image carries object
boxes, as in the public datasets. Used by the README's "Use your own data" (A/B/label walkthrough).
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
    for folder in ("A", "B", "label", "list"):
        (out / folder).mkdir(parents=True, exist_ok=True)

    def write(stem: str, before: int, after: int, mask: np.ndarray) -> str:
        shutil.copyfile(bench.path_of(bench.image(before)), out / "A" / f"{stem}.png")
        shutil.copyfile(bench.path_of(bench.image(after)), out / "B" / f"{stem}.png")
        cv2.imwrite(str(out / "label" / f"{stem}.png"), mask.astype(np.uint8) * 255)
        return f"{stem}.png"

    test = []
    for q in bench.by_role("query"):
        mask = np.zeros((q.height, q.width), bool)
        for a in bench.annotations_of(q.id):
            mask |= region_mask(a.segmentation, a.bbox, q.height, q.width)
        test.append(write(f"test_{q.id:04d}", bench.reference_of(q.id), q.id, mask))
    first: dict[object, object] = {}  # train place -> its first train pair
    for tp in sorted(bench.train_pairs, key=lambda t: t.id):
        first.setdefault(bench.image(tp.query_id).place, tp)
    train, val = [], []
    for i, tp in enumerate(first.values()):
        name = write(f"train_{tp.id:04d}", tp.reference_id, tp.query_id, bench.train_pair_mask(tp))
        (val if i % 4 == 3 else train).append(name)
    for split, names in (("train", train), ("val", val), ("test", test)):
        (out / "list" / f"{split}.txt").write_text("".join(f"{n}\n" for n in names), encoding="utf-8")
    print(f"{out}: {len(test)} test pairs, {len(train)} train and {len(val)} val pairs (one per train place)")


if __name__ == "__main__":
    main(*sys.argv[1:3])
