"""How well each proposal method finds the queries' changed objects: recall at IoU >= 0.5.

Run from a checkout, with the package installed:
``python benchmarks/proposal_recall.py [--max-boxes 20] [--iou 0.5] [overrides of eval ...]``
(default: the default preset, seed 0; e.g. ``data=synthetic_tiny`` or ``data.generator.seed=1``;
``proposal.<key>=<value>`` applies to the methods whose config has the key, e.g.
``--methods detector proposal.score_threshold=0.1``).

For every query image and every proposal method (grid5, dense, regions, detector, and gt, the oracle
ceiling) the boxes are computed as LCD-ICD computes them (``proposal_boxes``), and each annotated
changed object counts as found when one of the image's boxes overlaps it at IoU >= ``--iou``. Two
budgets of ``--max-boxes`` boxes per image: ``+grid5`` keeps grid5's six fixed boxes and the method's
first ``max-boxes`` boxes after them (every method here lists grid5 first, then its own boxes, best
first), ``total`` the first ``max-boxes`` boxes counting grid5's six, and the first budget's recall per
change kind (a query's boxes cannot show a ``disappeared`` object). Also printed: the mean number of
boxes per image (all of them, uncapped) and the milliseconds per image (the ``boxes`` call alone, the
image already decoded; ``detector``'s one-off prepare, which may train proposal_net, is not counted
and is printed apart). ``uptime`` is printed before and after: the CPU may be shared.

``--reference parts`` (or ``identity``; docs/architecture.md §6.15) adds a row per method, ``<method> +
reference``: the query's boxes plus its GT reference's own boxes (the same method on the map image,
the reference's first ``max-boxes`` after grid5) brought into the query's frame as LCD-ICD's
``reference_parts`` brings them (``reference_boxes``: a homography from the matched parts of the run's
``feature``, or the identity), so a ``disappeared`` object can be found; its ``ms / image`` is the
alignment and warping alone (the query's encoding excluded), its ``prepare`` the detector's (the map's
features and boxes, cached).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import torch
import yaml
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate
from omegaconf import OmegaConf
from torchvision.ops import box_iou

from lcdicd_zoo.cli import config_dir
from lcdicd_zoo.data.source import load_from_config
from lcdicd_zoo.data.tensors import to_tensor
from lcdicd_zoo.proposals import prepare_proposal, proposal_boxes, reads_ground_truth
from lcdicd_zoo.training import run_context

METHODS = ("grid5", "dense", "regions", "detector", "gt")
GRID5 = 6  # grid5's boxes, listed first by every method above


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--max-boxes", type=int, default=20, help="boxes per image counted (default 20)")
    parser.add_argument("--iou", type=float, default=0.5, help="IoU for a found object (default 0.5)")
    parser.add_argument("--methods", default=",".join(METHODS), help="comma-separated proposal/ options")
    parser.add_argument(
        "--reference", choices=["parts", "identity"], default=None,
        help="also count the GT reference's own boxes, aligned by LCD-ICD's reference_parts (this alignment)",
    )  # fmt: skip
    parser.add_argument("overrides", nargs="*", help="overrides of the eval config (data=..., proposal.*)")
    args = parser.parse_args()
    print(f"uptime: {os.popen('uptime').read().strip()}")
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        # proposal.* overrides (e.g. proposal.score_threshold=0.1) apply to the methods that have the key
        own = [o for o in args.overrides if o.startswith("proposal.")]
        shared = [o for o in args.overrides if o not in own]
        unused = set(own)
        base = compose("eval", overrides=shared)
        bench, _ = load_from_config(base.data)
        queries = sorted(bench.by_role("query"), key=lambda r: r.id)
        images = {q.id: to_tensor(bench.load_image(q)) for q in queries}
        n_objects = sum(len(bench.annotations_of(q.id)) for q in queries)
        context = run_context(base, Path("outputs/proposal_recall"))  # trains what is missing
        print(f"benchmark {bench.info.get('name')}: {len(queries)} queries, {n_objects} changed objects\n")
        rows = []
        for name in args.methods.split(","):
            cfg = compose("eval", overrides=[*shared, f"proposal={name}"])
            for o in own:
                key, value = o.split("=", 1)
                if OmegaConf.select(cfg, key) is not None:
                    OmegaConf.update(cfg, key, yaml.safe_load(value))
                    unused.discard(o)
            proposal = instantiate(cfg.proposal)
            t0 = time.perf_counter()
            prepare_proposal(proposal, bench, context)
            prepare_s = time.perf_counter() - t0
            found_extra = found_total = 0
            by_kind: dict[str, list[int]] = {}  # change kind -> [found (grid5 + max-boxes), objects]
            n_boxes, seconds = 0, 0.0
            for q in queries:
                anns = bench.annotations_of(q.id)
                t0 = time.perf_counter()
                boxes = proposal_boxes(proposal, images[q.id], anns).double()
                seconds += time.perf_counter() - t0
                n_boxes += len(boxes)
                if not anns:
                    continue
                gt = torch.tensor([a.xyxy for a in anns], dtype=torch.float64)
                for kept, counter in (
                    (boxes[: GRID5 + args.max_boxes], "extra"),
                    (boxes[: args.max_boxes], "total"),
                ):
                    hits = box_iou(gt, kept).amax(dim=1) >= args.iou
                    hit = int(hits.sum())
                    if counter == "extra":
                        found_extra += hit
                        for a, h in zip(anns, hits.tolist(), strict=True):
                            tally = by_kind.setdefault(str(a.change), [0, 0])
                            tally[0], tally[1] = tally[0] + int(h), tally[1] + 1
                    else:
                        found_total += hit
            rows.append(
                (
                    name,
                    found_extra,
                    found_total,
                    n_boxes / len(queries),
                    1000 * seconds / len(queries),
                    prepare_s,
                    by_kind,
                )
            )
            if args.reference:
                rows.append(reference_row(args, bench, queries, images, context, shared, own, name, cfg))
    if unused:
        raise SystemExit(f"no proposal method in --methods has {sorted(unused)}")
    k = args.max_boxes
    print(f"| proposal | recall@IoU{args.iou:g}, grid5 + {k} [%] | recall@IoU{args.iou:g}, {k} in all [%] "
          "| boxes / image | ms / image | prepare [s] |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- |")
    for name, fe, ft, nb, ms, ps, _ in rows:
        label = f"{name} (oracle)" if name.startswith("gt") else name
        print(
            f"| {label} | {100 * fe / n_objects:.1f} | {100 * ft / n_objects:.1f} | {nb:.1f} | {ms:.1f} "
            f"| {ps:.1f} |"
        )
    # a box drawn on the query cannot hold an object the query no longer shows (`disappeared`)
    kinds = sorted({kind for *_, by_kind in rows for kind in by_kind})
    print(f"\nrecall@IoU{args.iou:g}, grid5 + {k}, per change kind [%] (objects):")
    print("| proposal | " + " | ".join(kinds) + " |")
    print("| --- |" + " --- |" * len(kinds))
    for name, *_, by_kind in rows:
        cells = [f"{100 * by_kind[c][0] / by_kind[c][1]:.1f} ({by_kind[c][1]})" if c in by_kind else "-"
                 for c in kinds]  # fmt: skip
        print(f"| {name} | " + " | ".join(cells) + " |")
    print(f"\nuptime: {os.popen('uptime').read().strip()}")


def reference_row(args, bench, queries, images, context, shared, own, name, cfg) -> tuple:  # noqa: ANN001
    """The ``<name> + reference`` row: each query's boxes (``grid5 + max-boxes``, as the method's row)
    plus its GT reference's first ``max-boxes`` own boxes after grid5, warped by the detector's
    ``reference_boxes``; the ``total`` column counts ``max-boxes`` of each side."""
    over = [
        *shared,
        f"proposal={name}",
        "+reference_parts=parts",
        f"reference_parts.alignment={args.reference}",
    ]
    over += [o for o in own if OmegaConf.select(cfg, o.split("=", 1)[0]) is not None]
    lcfg = compose("eval", overrides=over)
    det = instantiate(lcfg.method.lcdicd, progress=False)
    t0 = time.perf_counter()
    det.prepare(bench, context)
    prepare_s = time.perf_counter() - t0
    found_extra = found_total = n_boxes = 0
    by_kind: dict[str, list[int]] = {}
    seconds = 0.0
    for q in queries:
        anns = bench.annotations_of(q.id)
        boxes, feats = det.encode(images[q.id], anns if reads_ground_truth(det.proposal) else None)
        t0 = time.perf_counter()
        ((warped, slots),) = det.reference_boxes(images[q.id], boxes, feats, [bench.reference_of(q.id)])
        seconds += time.perf_counter() - t0
        own_boxes = warped[slots >= GRID5]  # the reference's own boxes after its grid5, best first
        n_boxes += len(boxes) + len(warped)
        if not anns:
            continue
        gt = torch.tensor([a.xyxy for a in anns], dtype=torch.float64)
        for kept, counter in (
            (torch.cat([boxes[: GRID5 + args.max_boxes], own_boxes[: args.max_boxes]]), "extra"),
            (torch.cat([boxes[: args.max_boxes], own_boxes[: args.max_boxes]]), "total"),
        ):
            hits = box_iou(gt, kept.double()).amax(dim=1) >= args.iou
            if counter == "extra":
                found_extra += int(hits.sum())
                for a, h in zip(anns, hits.tolist(), strict=True):
                    tally = by_kind.setdefault(str(a.change), [0, 0])
                    tally[0], tally[1] = tally[0] + int(h), tally[1] + 1
            else:
                found_total += int(hits.sum())
    if args.reference == "parts":
        counts = det.alignment_counts
        why = ", ".join(f"{k} {counts[k]}" for k in ("few_matches", "ransac", "implausible"))
        print(f"{name} + reference: {counts['parts']} homographies, {counts['identity']} identity ({why})")
    label = f"{name} + reference ({args.reference})"
    return (
        label,
        found_extra,
        found_total,
        n_boxes / len(queries),
        1000 * seconds / len(queries),
        prepare_s,
        by_kind,
    )


if __name__ == "__main__":
    main()
