"""Why LCD-ICD is weaker given the GT reference than in the simultaneous setting: the part ranks.

For each query with changed objects, with ``proposal=gt`` (grid5 + the query's annotated boxes, an
oracle: the changed objects are parts of their own), this prints the ICD rank of the query's grid5
boxes (the largest of boxes 1-5) and of its changed-object boxes, (a) against the GT reference alone
(the GT-viewpoint setting) and (b) min-pooled over the top-Y LCD hypotheses (the simultaneous
setting, pooling=min). ICD can only find a changed object when its box ranks above the unchanged
parts; the last two lines give the share of changed-object boxes that rank above every grid5 box.

    python benchmarks/gt_viewpoint_ranks.py                       # default benchmark, feature=generic_ae
    python benchmarks/gt_viewpoint_ranks.py feature=hog data.generator.seed=1
"""

from __future__ import annotations

import sys

from hydra import compose, initialize_config_dir

from lcdicd_zoo.cli import config_dir
from lcdicd_zoo.commands.eval import build
from lcdicd_zoo.evaluation.protocol.engine import to_tensor


def main(overrides: list[str]) -> None:
    base = ["methods=[lcdicd]", "proposal=gt", "index=exact", "eval.progress=false",
            "output_dir=/tmp/lcdicd_gt_viewpoint_ranks"]  # fmt: skip
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        cfg = compose("eval", [*base, *overrides])
    plan = build(cfg)
    det, bench = plan.detectors["lcdicd"], plan.bench
    det.prepare(bench, plan.contexts["lcdicd"])
    grid_gt, obj_gt, grid_sim, obj_sim, above_gt, above_sim = [], [], [], [], [], []
    n_with = 0
    for q in plan.queries:
        anns = bench.annotations_of(q)
        if not anns:
            continue
        n_with += 1
        image = to_tensor(bench.load_image(bench.image(q)))
        _, feats = det.encode(image, anns)
        cand = plan.candidates[q]
        gt = det.index.lcd(feats, 1, det.weights, allowed_ids=cand, hypothesis_ids=[bench.reference_of(q)])
        r_gt = det.index.ranks(gt)[0].double()  # (parts,): box 0 the full image, 1-5 grid5, 6- objects
        sim = det.index.lcd(feats, det.n_hypotheses, det.weights, allowed_ids=cand)
        r_sim = det.index.ranks(sim).double().min(0).values
        for r, grid, obj, above in ((r_gt, grid_gt, obj_gt, above_gt), (r_sim, grid_sim, obj_sim, above_sim)):
            grid.append(float(r[1:6].max()))
            obj.extend(r[6:].tolist())
            above.extend((r[6:] > r[1:6].max()).double().tolist())
    mean = lambda v: sum(v) / len(v)  # noqa: E731
    print(f"{n_with} queries with changed objects, {len(obj_gt)} objects; ranks among "
          f"{gt.num_entries} database parts; feature={cfg.feature._target_.rsplit('.', 1)[-1]}")  # fmt: skip
    print("| setting | largest grid5 box rank (mean) | changed-object box rank (mean) "
          "| objects above every grid5 box |")  # fmt: skip
    print("| --- | --- | --- | --- |")
    print(f"| GT reference alone | {mean(grid_gt):.1f} | {mean(obj_gt):.1f} | {100 * mean(above_gt):.1f} % |")
    print(f"| top-{det.n_hypotheses}, min-pooled | {mean(grid_sim):.1f} | {mean(obj_sim):.1f} | "
          f"{100 * mean(above_sim):.1f} % |")  # fmt: skip


if __name__ == "__main__":
    main(sys.argv[1:])
